target_sources(coverit_core PRIVATE
  project.cpp
  pipeline.cpp
)
target_link_libraries(coverit_core PRIVATE nlohmann_json::nlohmann_json)
