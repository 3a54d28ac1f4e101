add_executable(test_mesh test_mesh.cpp)
target_link_libraries(test_mesh PRIVATE gouge_mesh gouge_scene gouge_geometry gouge_test_main)
catch_discover_tests(test_mesh PROPERTIES LABELS unit)
# The light library alone: links only gouge_mesh_core, so a dependency of the
# msh reader and writer on the scene or the builders fails this build.
add_executable(test_mesh_core test_mesh_core.cpp)
target_link_libraries(test_mesh_core PRIVATE gouge_mesh_core gouge_test_main)
catch_discover_tests(test_mesh_core PROPERTIES LABELS unit)
