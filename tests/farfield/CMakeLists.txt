# The far-field prediction (docs/farfield.md): planted face forces, face
# motion and dipole fields on a tiny.toml block, and a short FDEM run.
add_executable(test_farfield test_farfield.cpp)
target_link_libraries(test_farfield PRIVATE gouge_solver gouge_mesh gouge_scene gouge_postproc
  gouge_test_main OpenMP::OpenMP_CXX)
catch_discover_tests(test_farfield PROPERTIES LABELS unit)

# Bad input through the command line (needs the whole `gouge` executable).
if(TARGET gouge)
  add_test(NAME farfield.cli_green_bad_input
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_green.sh $<TARGET_FILE:gouge> ${CMAKE_BINARY_DIR}/test-out/farfield-cli
    ${PROJECT_SOURCE_DIR}/data/scenes/tiny.toml)
  set_tests_properties(farfield.cli_green_bad_input PROPERTIES LABELS unit)
endif()
