add_executable(coverit
  main.cpp
  cli_common.cpp
  project_input.cpp
  plan_input.cpp
  commands/info.cpp
  commands/convert.cpp
  commands/cover.cpp
  commands/devices.cpp
  commands/cut.cpp
  commands/plan.cpp
  commands/offset.cpp
  commands/simplify.cpp
  commands/etch.cpp
  commands/segment.cpp
  commands/flatten.cpp
  commands/guide.cpp
  commands/nest.cpp
  commands/slice.cpp
  commands/print.cpp
  commands/daemon_client.cpp
  print_stream.cpp
)
target_link_libraries(coverit PRIVATE coverit_core CLI11::CLI11 nlohmann_json::nlohmann_json)
coverit_configure_target(coverit)
target_link_libraries(coverit PRIVATE coverit_devices coverit_simulators coverit_jobs)
