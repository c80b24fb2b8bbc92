# coverit_core: the geometry pipeline. Each subfolder lists its own sources
# (target_sources) and the libraries it needs. CGAL is used only inside .cpp files (one
# algorithm per file), never in public headers.
add_library(coverit_core STATIC)
target_include_directories(coverit_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverit_core PUBLIC COVERIT_VERSION="${PROJECT_VERSION}")
target_link_libraries(coverit_core PUBLIC Threads::Threads)
coverit_configure_target(coverit_core)

add_subdirectory(common)
add_subdirectory(mesh)
add_subdirectory(print)
add_subdirectory(segment)
add_subdirectory(material)
add_subdirectory(project)
add_subdirectory(flatten)
add_subdirectory(export)
add_subdirectory(guide)
add_subdirectory(nest)
