<?xml version="1.0" encoding="UTF-8"?>
<!-- Silhouette Cameo 3: GP-GL over USB (Graphtec vendor id). Product id 0x112f and the
     bulk endpoints 0x01 OUT / 0x82 IN as the open Silhouette tools document them.
     GP-GL step 0.05 mm (20 units/mm); coordinates are written y,x. Two tool holders.
     USB bulk pushes back when the device is full; ESC ENQ tells ready/moving/no media. -->
<cutter schema="1" vendor="Silhouette" model="Cameo 3" protocol="gpgl">
  <transports>
    <usb vendor-id="0x0b4d" product-id="0x112f" interface="0" endpoint-out="0x01" endpoint-in="0x82"/>
  </transports>
  <units per-mm="20"/>
  <area width-mm="304.8" length-mm="3000"/>
  <speed min="1" max="10" default="5" unit="level"/>
  <force min="1" max="33" default="10" unit="level"/>
  <tools>
    <tool name="knife" kind="knife" slot="1" blade-offset-mm="0.9"/>
    <tool name="pen" kind="pen" slot="2"/>
  </tools>
  <buffer bytes="4096" fill="enq"/>
  <init>\e\x04</init>
  <end>H\x03</end>
  <quirks yx-order="true"/>
</cutter>
