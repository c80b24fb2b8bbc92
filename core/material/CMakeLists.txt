target_sources(coverit_core PRIVATE
  material.cpp
)
target_compile_definitions(coverit_core PRIVATE
  COVERIT_SOURCE_MATERIALS_DIR="${PROJECT_SOURCE_DIR}/firmware_profiles/materials")
