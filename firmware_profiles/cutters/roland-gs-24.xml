<?xml version="1.0" encoding="UTF-8"?>
<!-- Roland CAMM-1 GS-24: CAMM-GL III (HP-GL compatible mode), 0.025 mm step (40 units/mm),
     USB printer class (the kernel's usblp gives /dev/usb/lpN; bulk OUT pushes back).
     Roland DG vendor id; the product string is matched. Cutting width 584 mm, speed
     10-500 mm/s, blade force 30-250 gf. -->
<cutter schema="1" vendor="Roland DG" model="CAMM-1 GS-24" protocol="hpgl">
  <transports>
    <usb vendor-id="0x0b75" product-match="GS-24" interface="0" endpoint-out="0x01" endpoint-in="0x82" printer-class="true"/>
  </transports>
  <units per-mm="40"/>
  <area width-mm="584" length-mm="25000"/>
  <speed min="1" max="50" default="20" unit="cm/s"/>
  <force min="30" max="250" default="80" unit="g"/>
  <tools>
    <tool name="knife" kind="knife" slot="1" blade-offset-mm="0.25"/>
  </tools>
  <buffer bytes="4096" fill="none"/>
  <init>IN;</init>
  <end>PU;</end>
</cutter>
