<?xml version="1.0" encoding="UTF-8"?>
<!-- Cover-it material preset (schema: firmware_profiles/materials/README.md) -->
<material name="felt">
  <description>Wool or acrylic felt, 1 to 3 mm: forgives some stretch in every direction</description>
  <developability_tolerance>0.03</developability_tolerance>
  <stretch_limit>1.02</stretch_limit>
  <max_linf_stretch>1.25</max_linf_stretch>
  <thickness_mm>1.5</thickness_mm>
  <grain>none</grain>
  <one_sided>false</one_sided>
  <seam_allowance_mm>0</seam_allowance_mm>
  <grain_rotations_deg>any</grain_rotations_deg>
  <cut family="any" passes="2" overcut-mm="1.5"/>
  <cut family="gpgl" speed="3" force="33" passes="2" overcut-mm="1.5"/>
  <cut family="grbl" speed="600" passes="2" overcut-mm="1.5"/>
</material>
