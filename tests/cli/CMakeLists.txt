# Command-line tests: bad input (exit 2, clear message, nothing written),
# determinism of the written files, and meshio reading them with Debian's Python;
# the bad-input catalogue (catalogue.sh: every command, exit 1 leaves valid
# files marked incomplete, a full disk through fault_write.c).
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

# A disk that fills up, for the catalogue: LD_PRELOAD library (fault_write.c).
add_library(gouge_fault_write MODULE fault_write.c)
target_link_libraries(gouge_fault_write PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(gouge_fault_write PROPERTIES PREFIX "" OUTPUT_NAME fault_write
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# The bad-input catalogue: every command on truncated, corrupted, empty,
# non-UTF-8 and huge inputs, unwritable paths and a full disk (catalogue.sh).
# One short tiny run is shared by every case (fixture catalogue_run).
add_test(NAME cli.catalogue_run
  COMMAND bash -c "rm -rf '${CLI_OUT}/catalogue-base' && ${GOUGE_BIN} run ${CMAKE_SOURCE_DIR}/data/scenes/tiny.toml -o '${CLI_OUT}/catalogue-base' --until 2e-4 -q > /dev/null")
set_tests_properties(cli.catalogue_run PROPERTIES LABELS unit FIXTURES_SETUP catalogue_run)
add_test(NAME cli.catalogue
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/catalogue.sh ${GOUGE_BIN}
          $<TARGET_FILE:gouge_fault_write> ${CLI_OUT}/catalogue-base ${CLI_OUT}/catalogue
          ${CMAKE_SOURCE_DIR}/data/scenes/tiny.toml ${GOUGE_PYTHON})
# 155-210 s alone on the shared 2-core machine at load 7-11; over 300 s in the
# whole suite at -j2 there.
set_tests_properties(cli.catalogue PROPERTIES LABELS unit FIXTURES_REQUIRED catalogue_run
  RESOURCE_LOCK xvfb TIMEOUT 600)

# `gouge run` into a directory that already holds a mesh: reuse when the mesh
# values match, rebuild (or refuse under --keep-mesh) when they do not, a
# bodies scene run twice into one directory, and a run that meshes a bodies
# scene itself runs mesh.msh's mesh (rerun.sh).
add_test(NAME cli.rerun
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/rerun.sh ${GOUGE_BIN} ${CMAKE_SOURCE_DIR}
          ${CLI_OUT}/rerun ${GOUGE_PYTHON})
set_tests_properties(cli.rerun PROPERTIES LABELS unit TIMEOUT 300)

# Checkpoint and resume (resume.sh): SIGKILL at deterministic points (steps,
# the middle of an HDF5 write, the middle of a checkpoint) and at a random
# moment, then --resume, gives files bitwise identical to an uninterrupted
# run; refusals of another scene, build or a damaged checkpoint; gouge status.
add_test(NAME cli.resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh ${GOUGE_BIN} $<TARGET_FILE:gouge_fault_write>
          ${CMAKE_CURRENT_SOURCE_DIR}/resume.toml ${GOUGE_PYTHON} ${CLI_OUT}/resume)
set_tests_properties(cli.resume PROPERTIES LABELS unit TIMEOUT 300)

# A run stopped by a run guard exits 1 and leaves valid files marked
# complete = 0 (guard_run.sh, scene data/stability/guard_penetration.toml).
add_test(NAME cli.guard_run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/guard_run.sh ${GOUGE_BIN}
          ${CMAKE_SOURCE_DIR}/data/stability/guard_penetration.toml ${CLI_OUT}/guard ${GOUGE_PYTHON})
set_tests_properties(cli.guard_run PROPERTIES LABELS "unit;stability")
# ParaView-native output (xdmf.sh): frames.xmf / contacts.xmf of a short run
# read by meshio's TimeSeriesReader and compared with frames.h5, the contact
# VTU files, `gouge render --field contacts`, `gouge export --xdmf` on a run
# without the XDMF datasets, a killed run. sensors.h5 through xarray and
# postproc/paraview/chains.py under pvpython are skipped (exit 77, with the
# reason) where python3-xarray or paraview is not installed.
add_test(NAME cli.xdmf_run
  COMMAND bash -c "rm -rf '${CLI_OUT}/xdmf-run' && ${GOUGE_BIN} run ${CMAKE_CURRENT_SOURCE_DIR}/xdmf.toml -o '${CLI_OUT}/xdmf-run' --until 3e-3 -q > /dev/null")
set_tests_properties(cli.xdmf_run PROPERTIES LABELS unit FIXTURES_SETUP xdmf_run)
add_test(NAME cli.xdmf
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/xdmf.sh ${GOUGE_BIN} ${CLI_OUT}/xdmf-run
          ${CLI_OUT}/xdmf ${GOUGE_PYTHON})
set_tests_properties(cli.xdmf PROPERTIES LABELS unit FIXTURES_REQUIRED xdmf_run
  RESOURCE_LOCK xvfb TIMEOUT 300)
add_test(NAME cli.sensors_xarray
  COMMAND ${GOUGE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sensors_xarray.py ${CLI_OUT}/xdmf-run)
set_tests_properties(cli.sensors_xarray PROPERTIES LABELS unit FIXTURES_REQUIRED xdmf_run
  SKIP_RETURN_CODE 77)
add_test(NAME cli.paraview_chains
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paraview_chains.sh ${CMAKE_SOURCE_DIR}/postproc/paraview/chains.py
          ${CLI_OUT}/xdmf-run ${CLI_OUT}/paraview ${GOUGE_PYTHON})
set_tests_properties(cli.paraview_chains PROPERTIES LABELS unit FIXTURES_REQUIRED xdmf_run
  SKIP_RETURN_CODE 77 RESOURCE_LOCK xvfb TIMEOUT 300)
