<?xml version="1.0" encoding="UTF-8"?>
<!-- A generic Marlin 2.1 printer on a 32-bit board: 220 x 220 x 250 mm, 0.4 mm nozzle,
     1.75 mm filament, 250000 baud. Built with ADVANCED_OK ("ok N P B"), EMERGENCY_PARSER,
     AUTO_REPORT_TEMPERATURES and EXTENDED_CAPABILITIES_REPORT; BUFSIZE 4, RX_BUFFER_SIZE
     128, BLOCK_BUFFER_SIZE 16. Marlin 2.1 sends no "ok" after "Resend:". -->
<printer schema="1" vendor="Generic" model="Marlin 2 printer">
  <bed shape="rectangular" width-mm="220" depth-mm="220" height-mm="250" max-temp-c="110"/>
  <extruder nozzle-mm="0.4" filament-mm="1.75" max-temp-c="275"/>
  <serial baud="250000" dtr-reset="true" boot-s="1"/>
  <usb vendor-id="0x2341" product-id="0x0042"/>
  <usb vendor-id="0x0483" product-id="0x5740"/>
  <usb vendor-id="0x1a86" product-id="0x7523"/>
  <firmware flavour="marlin2" command-buffer="4" rx-buffer-bytes="128" planner-blocks="16"
            advanced-ok="true" emergency-parser="true" ok-after-resend="false" keepalive-s="2">
    <capability name="AUTOREPORT_TEMP"/>
    <capability name="EMERGENCY_PARSER"/>
  </firmware>
  <motion max-feed-mm-s="300"/>
  <start-gcode>
    G90
    M82
    M140 S[first_layer_bed_temperature]
    M104 S[first_layer_temperature]
    M190 S[first_layer_bed_temperature]
    M109 S[first_layer_temperature]
    G28
    G29 ; bed levelling (probe)
    G92 E0
    G1 Z0.3 F3000
    G1 X5 Y20 F5000
    G1 X5 Y120 E10 F1500 ; purge line
    G92 E0
  </start-gcode>
  <end-gcode>
    G91
    G1 E-2 F2700
    G1 Z10 F3000
    G90
    M104 S0
    M140 S0
    M107
    M84
  </end-gcode>
  <materials>
    <material name="pla" layer-height-mm="0.2" first-layer-height-mm="0.2" perimeters="2" top-layers="4" bottom-layers="3"
              infill-percent="15" infill-pattern="gyroid" nozzle-c="205" first-layer-nozzle-c="210" bed-c="60"
              first-layer-bed-c="65" fan-percent="100" print-speed-mm-s="60"/>
  </materials>
</printer>
