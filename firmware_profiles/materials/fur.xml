<?xml version="1.0" encoding="UTF-8"?>
<!-- Cover-it material preset (schema: firmware_profiles/materials/README.md) -->
<material name="fur">
  <description>Faux fur on a knitted backing: hides seams in its pile, which runs one way</description>
  <developability_tolerance>0.03</developability_tolerance>
  <stretch_limit>1.08</stretch_limit>
  <max_linf_stretch>1.3</max_linf_stretch>
  <thickness_mm>4.0</thickness_mm>
  <grain>nap</grain>
  <one_sided>true</one_sided>
  <seam_allowance_mm>6</seam_allowance_mm>
  <grain_rotations_deg>0</grain_rotations_deg>
  <cut family="any" passes="1" overcut-mm="2" from-back="true"/>
  <cut family="grbl" speed="500" passes="1" overcut-mm="2" from-back="true"/>
</material>
