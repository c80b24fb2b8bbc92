<?xml version="1.0" encoding="UTF-8"?>
<!-- Creality Ender-3: 220 x 220 x 250 mm print area (235 x 235 mm bed), 0.4 mm nozzle,
     1.75 mm filament. Creality's Marlin 1.1 at 115200 baud (CH340 USB serial, DTR reset).
     BUFSIZE 4, RX_BUFFER_SIZE 128, 16 planner blocks, no ADVANCED_OK, no emergency
     parser; "ok" after "Resend:". Bed to 100 °C, hot end to 260 °C (HEATER_0_MAXTEMP 275). -->
<printer schema="1" vendor="Creality" model="Ender-3">
  <bed shape="rectangular" width-mm="220" depth-mm="220" height-mm="250" max-temp-c="100"/>
  <extruder nozzle-mm="0.4" filament-mm="1.75" max-temp-c="260"/>
  <serial baud="115200" dtr-reset="true" boot-s="2"/>
  <usb vendor-id="0x1a86" product-id="0x7523"/>
  <firmware flavour="marlin" command-buffer="4" rx-buffer-bytes="128" planner-blocks="16"
            advanced-ok="false" emergency-parser="false" ok-after-resend="true" keepalive-s="2"/>
  <motion max-feed-mm-s="500"/>
  <start-gcode>
    G90
    M82 ; absolute extrusion
    M140 S[first_layer_bed_temperature]
    M104 S[first_layer_temperature]
    M190 S[first_layer_bed_temperature]
    M109 S[first_layer_temperature]
    G28 ; home all axes
    G92 E0
    G1 Z2.0 F3000
    G1 X0.1 Y20 Z0.3 F5000.0 ; purge line start
    G1 X0.1 Y200.0 Z0.3 F1500.0 E15
    G1 X0.4 Y200.0 Z0.3 F5000.0
    G1 X0.4 Y20 Z0.3 F1500.0 E30
    G92 E0
    G1 Z2.0 F3000
  </start-gcode>
  <end-gcode>
    G91
    G1 E-2 F2700
    G1 Z10 F3000
    G90
    G1 X0 Y220 F3000
    M106 S0
    M104 S0
    M140 S0
    M84 X Y E
  </end-gcode>
  <materials>
    <material name="pla" layer-height-mm="0.2" first-layer-height-mm="0.28" perimeters="2" top-layers="4" bottom-layers="4"
              infill-percent="20" infill-pattern="grid" nozzle-c="200" first-layer-nozzle-c="205" bed-c="60"
              first-layer-bed-c="60" fan-percent="100" print-speed-mm-s="50"/>
    <material name="petg" layer-height-mm="0.2" first-layer-height-mm="0.28" perimeters="3" top-layers="4" bottom-layers="4"
              infill-percent="20" infill-pattern="grid" nozzle-c="235" first-layer-nozzle-c="235" bed-c="80"
              first-layer-bed-c="80" fan-percent="40" print-speed-mm-s="40"/>
  </materials>
</printer>
