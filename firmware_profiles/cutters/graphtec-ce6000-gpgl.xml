<?xml version="1.0" encoding="UTF-8"?>
<!-- Graphtec CE6000-60 in its native GP-GL mode (panel: COMMAND = GP-GL, STEP SIZE
     0.1 mm, the default; 0.05/0.025/0.01 mm are panel choices, so change units per-mm to
     match). Serial 9600 8N1 XON/XOFF as set on the panel; USB by product string. -->
<cutter schema="1" vendor="Graphtec" model="CE6000-60 (GP-GL)" protocol="gpgl">
  <transports>
    <usb vendor-id="0x0b4d" product-match="CE6000" interface="0" endpoint-out="0x01" endpoint-in="0x82"/>
    <serial baud="9600" data-bits="8" parity="none" stop-bits="1" flow="xonxoff"/>
  </transports>
  <units per-mm="10"/>
  <area width-mm="603" length-mm="50000"/>
  <speed min="1" max="60" default="30" unit="cm/s"/>
  <force min="1" max="31" default="14" unit="level"/>
  <tools>
    <tool name="knife" kind="knife" slot="1" blade-offset-mm="0.3"/>
    <tool name="pen" kind="pen" slot="2"/>
  </tools>
  <buffer bytes="4096" fill="xonxoff" xoff-at="2048" xon-at="512"/>
  <init>\e\x04</init>
  <end>H\x03</end>
</cutter>
