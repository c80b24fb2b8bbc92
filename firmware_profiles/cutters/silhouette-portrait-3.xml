<?xml version="1.0" encoding="UTF-8"?>
<!-- Silhouette Portrait 3: GP-GL over USB, product id 0x113a, one tool holder, 8 inch
     (203 mm) cut width. Same step (0.05 mm) and y,x order as the Cameo line. -->
<cutter schema="1" vendor="Silhouette" model="Portrait 3" protocol="gpgl">
  <transports>
    <usb vendor-id="0x0b4d" product-id="0x113a" interface="0" endpoint-out="0x01" endpoint-in="0x82"/>
  </transports>
  <units per-mm="20"/>
  <area width-mm="203" length-mm="3000"/>
  <speed min="1" max="30" default="10" unit="level"/>
  <force min="1" max="33" default="10" unit="level"/>
  <tools>
    <tool name="knife" kind="knife" slot="1" blade-offset-mm="0.9"/>
    <tool name="pen" kind="pen" slot="1"/>
  </tools>
  <buffer bytes="4096" fill="enq"/>
  <init>\e\x04</init>
  <end>H\x03</end>
  <quirks yx-order="true"/>
</cutter>
