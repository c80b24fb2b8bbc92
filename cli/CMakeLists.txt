add_executable(coverit
  main.cpp
  cli_common.cpp
  commands/info.cpp
  commands/convert.cpp
  commands/nest.cpp
)
target_link_libraries(coverit PRIVATE coverit_core CLI11::CLI11 nlohmann_json::nlohmann_json)
coverit_configure_target(coverit)
