# core/print: the model to print. offset (signed distance + marching cubes), simplify
# (vertex removal + Delaunay refill), CGAL edge collapse as a baseline, Hausdorff distance,
# seams and etched grooves. CGAL only in surface_distance.cpp, edge_collapse.cpp and
# ray_cast.cpp.
target_sources(coverit_core PRIVATE
  primitives.cpp
  surface_distance.cpp
  marching_cubes.cpp
  offset.cpp
  hausdorff.cpp
  simplify.cpp
  edge_collapse.cpp
  slicer.cpp
  stand_up.cpp
  seams.cpp
  ray_cast.cpp
  groove.cpp
)
