# Tests of jobs/ (the coveritd job controller): model, store, spool, controller, API.
coverit_add_test(test_jobs_store store_test.cpp coverit_jobs)
coverit_add_test(test_jobs_controller controller_test.cpp coverit_jobs)
coverit_add_test(test_jobs_api_server api_server_test.cpp coverit_jobs)
coverit_add_test(test_jobs_coveritd coveritd_test.cpp coverit_jobs)
add_dependencies(test_jobs_coveritd coveritd coverit)
coverit_add_test(test_jobs_replug replug_test.cpp coverit_jobs)
coverit_add_test(test_jobs_detect detect_test.cpp coverit_jobs)
coverit_add_test(test_jobs_service_files service_files_test.cpp coverit_jobs)
target_compile_definitions(test_jobs_service_files PRIVATE COVERIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" COVERIT_BUILD_DIR="${CMAKE_BINARY_DIR}"
                           COVERIT_CMAKE_COMMAND="${CMAKE_COMMAND}")
add_dependencies(test_jobs_service_files coverit coveritd coverit-sim)
coverit_add_test(test_jobs_api_projects api_projects_test.cpp coverit_jobs)
