<?xml version="1.0" encoding="UTF-8"?>
<!-- A GRBL 1.1 machine carrying a drag knife on Z: 115200 baud 8N1, a 128-byte serial RX
     buffer (filled by character counting against `ok`), a 15-block planner (`Bf:`).
     Coordinates in mm with 3 decimals (1000 units/mm). -->
<cutter schema="1" vendor="Generic" model="GRBL drag knife" protocol="grbl">
  <transports>
    <serial baud="115200" data-bits="8" parity="none" stop-bits="1" flow="none"/>
  </transports>
  <units per-mm="1000"/>
  <area width-mm="300" length-mm="400"/>
  <speed min="60" max="6000" default="1500" unit="mm/min"/>
  <force min="0" max="1000" default="500" unit="level"/>
  <tools>
    <tool name="knife" kind="knife" slot="1" blade-offset-mm="0.25"/>
    <tool name="pen" kind="pen" slot="1"/>
  </tools>
  <buffer bytes="128" fill="grbl-count" planner-blocks="15"/>
  <init>G21\nG90\n</init>
  <end>G0 X0 Y0\n</end>
  <grbl tool-control="z" z-up-mm="2" z-down-mm="-0.3"/>
</cutter>
