<?xml version="1.0" encoding="UTF-8"?>
<!-- Cover-it material preset (schema: firmware_profiles/materials/README.md) -->
<material name="leather">
  <description>Thin leather, 0.8 to 1.2 mm: stretches a little when wet, has a grain</description>
  <developability_tolerance>0.006</developability_tolerance>
  <stretch_limit>1.03</stretch_limit>
  <max_linf_stretch>1.1</max_linf_stretch>
  <thickness_mm>1.0</thickness_mm>
  <grain>lengthwise</grain>
  <one_sided>true</one_sided>
  <seam_allowance_mm>5</seam_allowance_mm>
  <grain_rotations_deg>0,180</grain_rotations_deg>
  <cut family="any" passes="3" overcut-mm="1"/>
  <cut family="grbl" speed="400" passes="3"/>
</material>
