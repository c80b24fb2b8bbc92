<?xml version="1.0" encoding="UTF-8"?>
<!-- Cover-it material preset (schema: firmware_profiles/materials/README.md) -->
<material name="paper">
  <description>Paper or card, 0.1 to 0.3 mm: does not stretch at all, patches must be nearly developable</description>
  <developability_tolerance>0.002</developability_tolerance>
  <stretch_limit>1.01</stretch_limit>
  <max_linf_stretch>1.01</max_linf_stretch>
  <thickness_mm>0.2</thickness_mm>
  <grain>lengthwise</grain>
  <one_sided>true</one_sided>
  <seam_allowance_mm>8</seam_allowance_mm>
  <grain_rotations_deg>0,180</grain_rotations_deg>
  <cut family="any" passes="1" overcut-mm="0.5"/>
</material>
