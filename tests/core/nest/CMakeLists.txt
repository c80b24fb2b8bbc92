coverit_add_test(test_core_nest_check check_test.cpp)
coverit_add_test(test_core_nest_nest nest_test.cpp)
target_compile_definitions(test_core_nest_check PRIVATE COVERIT_ESICUP_DIR="${PROJECT_SOURCE_DIR}/../shared/data/esicup")
coverit_add_test(test_core_nest_nfp nfp_test.cpp)
