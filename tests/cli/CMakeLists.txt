coverit_add_test(test_cli_coverit coverit_cli_test.cpp nlohmann_json::nlohmann_json)
add_dependencies(test_cli_coverit coverit coveritd coverit-sim)
coverit_add_test(test_cli_nest nest_cli_test.cpp nlohmann_json::nlohmann_json)
add_dependencies(test_cli_nest coverit)
