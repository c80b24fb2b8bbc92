<?xml version="1.0" encoding="UTF-8"?>
<!-- Graphtec CE6000-60 set to the HP-GL command mode (panel: COMMAND = HP-GL).
     HP-GL step 0.025 mm (40 units/mm, 1016 per inch). Serial interface set on the panel
     to 9600 8N1 XON/XOFF; USB (Graphtec vendor id; the product id is not given here, so the
     product string is matched). Cut width 603 mm. -->
<cutter schema="1" vendor="Graphtec" model="CE6000-60 (HP-GL)" protocol="hpgl">
  <transports>
    <usb vendor-id="0x0b4d" product-match="CE6000" interface="0" endpoint-out="0x01" endpoint-in="0x82"/>
    <serial baud="9600" data-bits="8" parity="none" stop-bits="1" flow="xonxoff"/>
  </transports>
  <units per-mm="40"/>
  <area width-mm="603" length-mm="50000"/>
  <speed min="1" max="60" default="30" unit="cm/s"/>
  <force min="1" max="31" default="14" unit="level"/>
  <tools>
    <tool name="knife" kind="knife" slot="1" blade-offset-mm="0.3"/>
    <tool name="pen" kind="pen" slot="2"/>
  </tools>
  <buffer bytes="4096" fill="xonxoff" xoff-at="2048" xon-at="512"/>
  <init>IN;</init>
  <end>PU;SP0;</end>
</cutter>
