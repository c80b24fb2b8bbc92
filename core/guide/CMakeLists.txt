# core/guide: patch colours (CIEDE2000 colouring), fold poses, assembly order, file bundle.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_sources(coverit_core PRIVATE
  colour.cpp
  guide.cpp
)
target_link_libraries(coverit_core PRIVATE Eigen3::Eigen)
