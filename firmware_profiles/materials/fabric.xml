<?xml version="1.0" encoding="UTF-8"?>
<!-- Cover-it material preset (schema: firmware_profiles/materials/README.md) -->
<material name="fabric">
  <description>Woven cotton or linen: shears along the bias, keeps a grain</description>
  <developability_tolerance>0.01</developability_tolerance>
  <stretch_limit>1.04</stretch_limit>
  <thickness_mm>0.4</thickness_mm>
  <grain>lengthwise</grain>
  <one_sided>true</one_sided>
</material>
