<?xml version="1.0" encoding="UTF-8"?>
<!-- Cover-it material preset (schema: firmware_profiles/materials/README.md) -->
<material name="vinyl">
  <description>Adhesive vinyl film: stretches slightly when warmed</description>
  <developability_tolerance>0.004</developability_tolerance>
  <stretch_limit>1.02</stretch_limit>
  <max_linf_stretch>1.08</max_linf_stretch>
  <thickness_mm>0.1</thickness_mm>
  <grain>none</grain>
  <one_sided>true</one_sided>
  <seam_allowance_mm>0</seam_allowance_mm>
  <grain_rotations_deg>any</grain_rotations_deg>
  <cut family="any" passes="1" overcut-mm="0.5"/>
</material>
