# core/flatten: charts → true-scale 2D patches. CGAL only in cgal_*.cpp (one algorithm each).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET GLOBAL polyclipping)
target_sources(coverit_core PRIVATE
  charts.cpp
  charts_io.cpp
  distortion.cpp
  simple_polygon.cpp
  arap.cpp
  cgal_lscm.cpp
  cgal_arap.cpp
  flatten.cpp
  outline.cpp
)
target_include_directories(coverit_core PRIVATE ${EIGEN3_INCLUDE_DIR})
target_link_libraries(coverit_core PRIVATE CGAL::CGAL PkgConfig::POLYCLIPPING)
