# Tests of jobs/ (the coveritd job controller): model, store, spool, controller, API.
coverit_add_test(test_jobs_store store_test.cpp coverit_jobs)
coverit_add_test(test_jobs_controller controller_test.cpp coverit_jobs)
coverit_add_test(test_jobs_api_server api_server_test.cpp coverit_jobs)
coverit_add_test(test_jobs_coveritd coveritd_test.cpp coverit_jobs)
add_dependencies(test_jobs_coveritd coveritd coverit)
coverit_add_test(test_jobs_api_projects api_projects_test.cpp coverit_jobs)
