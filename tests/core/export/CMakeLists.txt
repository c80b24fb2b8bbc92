coverit_add_test(test_core_export_writers writers_test.cpp)
find_package(PNG REQUIRED)
coverit_add_test(test_core_export_render_scale render_scale_test.cpp PNG::PNG)
