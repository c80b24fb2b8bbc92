<?xml version="1.0" encoding="UTF-8"?>
<!-- Cover-it material preset (schema: firmware_profiles/materials/README.md) -->
<material name="fabric">
  <description>Woven cotton or linen: shears along the bias, keeps a grain</description>
  <developability_tolerance>0.01</developability_tolerance>
  <stretch_limit>1.04</stretch_limit>
  <max_linf_stretch>1.2</max_linf_stretch>
  <thickness_mm>0.4</thickness_mm>
  <grain>lengthwise</grain>
  <one_sided>true</one_sided>
  <seam_allowance_mm>10</seam_allowance_mm>
  <grain_rotations_deg>0,180</grain_rotations_deg>
  <cut family="any" passes="1" overcut-mm="1"/>
</material>
