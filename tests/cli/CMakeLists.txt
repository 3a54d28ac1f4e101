# Command-line tests: bad input (exit 2, clear message, nothing written),
# determinism of the written files, and meshio reading them with Debian's Python.
set(GOUGE_BIN $<TARGET_FILE:gouge>)
set(CLI_OUT ${CMAKE_BINARY_DIR}/test-out)

add_test(NAME cli.bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh ${GOUGE_BIN} ${CLI_OUT}/bad)
set_tests_properties(cli.bad_input PROPERTIES LABELS unit)

add_test(NAME cli.mesh_tiny
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mesh_twice.sh ${GOUGE_BIN}
          ${CMAKE_SOURCE_DIR}/data/scenes/tiny.toml ${CLI_OUT}/tiny)
set_tests_properties(cli.mesh_tiny PROPERTIES LABELS unit FIXTURES_SETUP tiny_mesh)

add_test(NAME cli.meshio_reads_tiny
  COMMAND ${GOUGE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/meshio_read.py ${CLI_OUT}/tiny)
set_tests_properties(cli.meshio_reads_tiny PROPERTIES LABELS unit FIXTURES_REQUIRED tiny_mesh)

add_test(NAME cli.check_scenes
  COMMAND bash -c "for s in ${CMAKE_SOURCE_DIR}/data/scenes/*.toml ${CMAKE_SOURCE_DIR}/data/verification/*.toml; do [ -e \"$s\" ] || continue; ${GOUGE_BIN} check \"$s\" > /dev/null || { echo \"check failed: $s\"; exit 1; }; done")
set_tests_properties(cli.check_scenes PROPERTIES LABELS unit)

# docs/scene-format.md embeds the output of `gouge check --list --markdown`.
add_test(NAME cli.scene_doc_in_sync
  COMMAND bash -c "${GOUGE_BIN} check --list --markdown > scene-table.md && grep -F -x -f scene-table.md ${CMAKE_SOURCE_DIR}/docs/scene-format.md | diff -q - scene-table.md > /dev/null || { echo 'docs/scene-format.md is out of date: regenerate its table with gouge check --list --markdown'; exit 1; }"
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(cli.scene_doc_in_sync PROPERTIES LABELS unit)
