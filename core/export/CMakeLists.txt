# core/export: SVG, DXF (R12), PDF (cairo, tiled 1:1) writers and the pre-nesting grid layout.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)
target_sources(coverit_core PRIVATE
  svg.cpp
  dxf.cpp
  pdf.cpp
  patch_layout.cpp
  gltf.cpp
  assembly_sheet.cpp
)
target_link_libraries(coverit_core PRIVATE PkgConfig::CAIRO)
target_link_libraries(coverit_core PRIVATE nlohmann_json::nlohmann_json)
