target_sources(coverit_core PRIVATE
  mesh.cpp
  weld.cpp
  stl.cpp
  obj.cpp
  off.cpp
  ply.cpp
  threemf.cpp
  mesh_io.cpp
  validate.cpp
  self_intersections.cpp
  repair.cpp
)
target_link_libraries(coverit_core PRIVATE CGAL::CGAL tinyxml2::tinyxml2 PkgConfig::LIBZIP)
