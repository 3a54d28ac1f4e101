# Unit tests of the analysis steps on synthetic inputs with known answers, the
# HDF5 readers on interrupted files, the VTU export (read back by meshio) and
# a headless render.
file(GLOB TEST_POSTPROC_SRC CONFIGURE_DEPENDS *.cpp)
add_executable(test_postproc ${TEST_POSTPROC_SRC})
target_link_libraries(test_postproc PRIVATE gouge_postproc gouge_test_main)
# Renders start a private Xvfb: one such test at a time.
catch_discover_tests(test_postproc PROPERTIES LABELS unit RESOURCE_LOCK xvfb)
# The interrupted-file tests edit HDF5 files directly.
target_include_directories(test_postproc PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(test_postproc PRIVATE ${HDF5_C_LIBRARIES})

# Bad input through the command line (needs the whole `gouge` executable).
if(TARGET gouge)
  add_test(NAME postproc.cli_bad_input
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_postproc.sh $<TARGET_FILE:gouge> ${CMAKE_BINARY_DIR}/test-out/postproc-cli)
  set_tests_properties(postproc.cli_bad_input PROPERTIES LABELS unit RESOURCE_LOCK xvfb)
endif()
