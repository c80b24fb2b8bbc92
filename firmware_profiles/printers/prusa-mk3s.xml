<?xml version="1.0" encoding="UTF-8"?>
<!-- Original Prusa i3 MK3S: 250 x 210 x 210 mm, 0.4 mm nozzle, 1.75 mm filament.
     Prusa-Firmware (a Marlin 1.0 fork) at 115200 baud over the Einsy's USB serial; opening
     the port resets the board (DTR). 4 commands queued, 128-byte RX ring, 16 planner blocks,
     no ADVANCED_OK, "ok" after every "Resend:". Start G-code without the Prusa-only
     M862.x/G80 checks so that any Marlin host runs it. -->
<printer schema="1" vendor="Prusa Research" model="Original Prusa i3 MK3S">
  <bed shape="rectangular" width-mm="250" depth-mm="210" height-mm="210" max-temp-c="120"/>
  <extruder nozzle-mm="0.4" filament-mm="1.75" max-temp-c="300"/>
  <serial baud="115200" dtr-reset="true" boot-s="2"/>
  <usb vendor-id="0x2c99" product-id="0x0002"/>
  <firmware flavour="marlin" command-buffer="4" rx-buffer-bytes="128" planner-blocks="16"
            advanced-ok="false" emergency-parser="false" ok-after-resend="true" keepalive-s="2">
    <capability name="AUTOREPORT_TEMP"/>
  </firmware>
  <motion max-feed-mm-s="200"/>
  <start-gcode>
    G90 ; absolute coordinates
    M83 ; relative extrusion
    M104 S[first_layer_temperature]
    M140 S[first_layer_bed_temperature]
    M190 S[first_layer_bed_temperature]
    M109 S[first_layer_temperature]
    G28 ; home all axes
    G1 Z0.2 F720
    G1 Y-3.0 F1000.0 ; outside the print area
    G92 E0.0
    G1 X60.0 E9.0 F1000.0 ; intro line
    G1 X100.0 E12.5 F1000.0
    G92 E0.0
  </start-gcode>
  <end-gcode>
    G1 E-1 F2100 ; retract
    G1 Z+1 F720
    M104 S0
    M140 S0
    M107
    G1 X0 Y200 F3000 ; present the print
    M84 ; motors off
  </end-gcode>
  <materials>
    <material name="pla" layer-height-mm="0.2" first-layer-height-mm="0.2" perimeters="2" top-layers="5" bottom-layers="4"
              infill-percent="15" infill-pattern="gyroid" nozzle-c="210" first-layer-nozzle-c="215" bed-c="60"
              first-layer-bed-c="60" fan-percent="100" print-speed-mm-s="60"/>
    <material name="petg" layer-height-mm="0.2" first-layer-height-mm="0.2" perimeters="2" top-layers="5" bottom-layers="4"
              infill-percent="15" infill-pattern="gyroid" nozzle-c="240" first-layer-nozzle-c="230" bed-c="90"
              first-layer-bed-c="85" fan-percent="50" print-speed-mm-s="50"/>
  </materials>
</printer>
