<?xml version="1.0" encoding="UTF-8"?>
<!-- A generic HP-GL vinyl cutter on a serial line: 9600 baud, 8 data bits, no parity,
     1 stop bit, XON/XOFF. 40 units/mm (1016 per inch, not 1021). -->
<cutter schema="1" vendor="Generic" model="HP-GL serial cutter" protocol="hpgl">
  <transports>
    <serial baud="9600" data-bits="8" parity="none" stop-bits="1" flow="xonxoff"/>
  </transports>
  <units per-mm="40"/>
  <area width-mm="600" length-mm="10000"/>
  <speed min="1" max="80" default="20" unit="cm/s"/>
  <force min="10" max="400" default="80" unit="g"/>
  <tools>
    <tool name="knife" kind="knife" slot="1" blade-offset-mm="0.25"/>
    <tool name="pen" kind="pen" slot="2"/>
  </tools>
  <buffer bytes="1024" fill="xonxoff" xoff-at="512" xon-at="128"/>
  <init>IN;PA;</init>
  <end>PU;SP0;</end>
</cutter>
