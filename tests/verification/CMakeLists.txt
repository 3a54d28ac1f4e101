# Verification tests: the solver against analytic solutions (docs/verification.md).
# Each case reads its scene from data/verification/, prints the measured error
# and its tolerance, and asserts the tolerance.
file(GLOB GOUGE_TEST_VERIFICATION_SRC CONFIGURE_DEPENDS *.cpp)
add_executable(test_verification ${GOUGE_TEST_VERIFICATION_SRC})
target_link_libraries(test_verification PRIVATE gouge_solver gouge_mesh gouge_scene gouge_test_main)
catch_discover_tests(test_verification PROPERTIES LABELS verification)
