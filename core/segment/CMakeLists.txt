target_sources(coverit_core PRIVATE
  face_graph.cpp
  cone.cpp
  segment.cpp
  segment_options.cpp
  segment_session.cpp
  segment_tools.cpp
  ambient_occlusion.cpp
  chart_lscm.cpp
  lscm_solver.cpp
  stretch.cpp
  preview.cpp
)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(CGAL_Eigen3_support)
target_link_libraries(coverit_core PRIVATE Eigen3::Eigen CGAL::Eigen3_support)
