# coverit_core: the geometry pipeline. CGAL is used only inside .cpp files (one
# algorithm per file), never in public headers.
add_library(coverit_core STATIC
  common/error.cpp
  common/units.cpp
  mesh/mesh.cpp
  mesh/weld.cpp
  mesh/stl.cpp
  mesh/obj.cpp
  mesh/off.cpp
  mesh/ply.cpp
  mesh/threemf.cpp
  mesh/mesh_io.cpp
  mesh/validate.cpp
  mesh/self_intersections.cpp
  mesh/repair.cpp
)
target_include_directories(coverit_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverit_core PUBLIC COVERIT_VERSION="${PROJECT_VERSION}")
target_link_libraries(coverit_core
  PUBLIC Threads::Threads
  PRIVATE CGAL::CGAL tinyxml2::tinyxml2 PkgConfig::LIBZIP)
coverit_configure_target(coverit_core)
# CGAL's own headers warn under -Wshadow/-Wnull-dereference; they are system headers
# through the imported target, so our warnings stay on for our code.
