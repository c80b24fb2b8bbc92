# coverit_jobs: job model, durable store (SQLite), spool, device workers, HTTP API; and
# the coveritd daemon (docs/daemon.md).
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
# The coverit binary and the tests link coverit_jobs from other folders.
set_target_properties(SQLite::SQLite3 OpenSSL::Crypto PROPERTIES IMPORTED_GLOBAL TRUE)

add_library(coverit_jobs STATIC
  jobs_library.cpp
  job.cpp
  spool.cpp
  store.cpp
  config.cpp
  detect.cpp
  sim_faults.cpp
  execute.cpp
  controller.cpp
  api_server.cpp
  api_projects.cpp
  client.cpp
)
target_include_directories(coverit_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverit_jobs
  PUBLIC coverit_devices coverit_simulators nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto PkgConfig::HTTPLIB)
coverit_configure_target(coverit_jobs)

add_executable(coveritd coveritd_main.cpp)
target_link_libraries(coveritd PRIVATE coverit_jobs CLI11::CLI11)
target_compile_definitions(coveritd PRIVATE COVERIT_MODELS_DIR="${COVERIT_DATA_DIR}/meshes")
coverit_configure_target(coveritd)
