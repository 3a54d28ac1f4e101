file(GLOB GOUGE_TEST_SOLVER_SRC CONFIGURE_DEPENDS *.cpp)
# test_absorbing*.cpp are verification cases (label verification), built apart.
list(FILTER GOUGE_TEST_SOLVER_SRC EXCLUDE REGEX "/test_absorbing[^/]*\\.cpp$")
add_executable(test_solver ${GOUGE_TEST_SOLVER_SRC})
target_include_directories(test_solver PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(test_solver PRIVATE gouge_solver gouge_mesh gouge_scene gouge_geometry gouge_test_main
  ${HDF5_C_LIBRARIES} OpenMP::OpenMP_CXX)
catch_discover_tests(test_solver PROPERTIES LABELS unit)

file(GLOB GOUGE_TEST_ABSORBING_SRC CONFIGURE_DEPENDS test_absorbing*.cpp)
add_executable(test_absorbing ${GOUGE_TEST_ABSORBING_SRC})
target_link_libraries(test_absorbing PRIVATE gouge_solver gouge_mesh gouge_scene gouge_test_main
  OpenMP::OpenMP_CXX)
catch_discover_tests(test_absorbing PROPERTIES LABELS verification)
