# Nesting: no-fit polygons and exact checks with Clipper (Debian libpolyclipping-dev).
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET GLOBAL polyclipping)
target_sources(coverit_core PRIVATE
  engine.cpp
  nest.cpp
  esicup.cpp
)
target_link_libraries(coverit_core PRIVATE PkgConfig::POLYCLIPPING nlohmann_json::nlohmann_json)
