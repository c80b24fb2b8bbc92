coverit_add_test(test_core_guide_colour colour_test.cpp)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
coverit_add_test(test_core_guide_guide guide_test.cpp nlohmann_json::nlohmann_json Eigen3::Eigen)
