file(GLOB GOUGE_TEST_SOLVER_SRC CONFIGURE_DEPENDS *.cpp)
add_executable(test_solver ${GOUGE_TEST_SOLVER_SRC})
target_include_directories(test_solver PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(test_solver PRIVATE gouge_solver gouge_mesh gouge_scene gouge_geometry gouge_test_main
  ${HDF5_C_LIBRARIES} OpenMP::OpenMP_CXX)
catch_discover_tests(test_solver PROPERTIES LABELS unit)
