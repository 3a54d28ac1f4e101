# Stability suite (docs/verification.md, "Stability suite"): hard cases that
# must either run with a bounded energy error or stop with a clear SolverError.
# Each case prints its measured figure and asserts which outcome it expects.
file(GLOB GOUGE_TEST_STABILITY_SRC CONFIGURE_DEPENDS *.cpp)
add_executable(test_stability ${GOUGE_TEST_STABILITY_SRC})
target_include_directories(test_stability PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_stability PRIVATE gouge_solver gouge_mesh gouge_scene gouge_test_main)
catch_discover_tests(test_stability PROPERTIES LABELS stability)
