<!-- expect-line: 6 expect: vendor-id -->
<printer schema="1" vendor="V" model="M">
  <bed shape="rectangular" width-mm="200" depth-mm="200" height-mm="200" max-temp-c="100"/>
  <extruder nozzle-mm="0.4" filament-mm="1.75" max-temp-c="260"/>
  <serial baud="115200" dtr-reset="true"/>
  <usb vendor-id="0x12345" product-id="0x0001"/>
  <firmware flavour="marlin" command-buffer="4" rx-buffer-bytes="128" planner-blocks="16"/>
  <motion max-feed-mm-s="200"/>
  <start-gcode>G28</start-gcode>
  <end-gcode>M84</end-gcode>
  <materials>
    <material name="pla" layer-height-mm="0.2" perimeters="2" infill-percent="15" nozzle-c="210" bed-c="60"/>
  </materials>
</printer>
