add_executable(test_scene test_scene.cpp)
target_link_libraries(test_scene PRIVATE gouge_scene gouge_test_main)
catch_discover_tests(test_scene PROPERTIES LABELS unit)
