# core/print: the model to print. offset (signed distance + marching cubes), simplify
# (vertex removal + Delaunay refill), CGAL edge collapse as a baseline, Hausdorff distance.
# CGAL only in surface_distance.cpp and edge_collapse.cpp.
target_sources(coverit_core PRIVATE
  primitives.cpp
  surface_distance.cpp
  marching_cubes.cpp
  offset.cpp
  hausdorff.cpp
  simplify.cpp
  edge_collapse.cpp
  slicer.cpp
)
