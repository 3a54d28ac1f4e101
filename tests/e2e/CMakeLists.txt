# End to end: data/scenes/tiny.toml through mesh, run, analyze, export and
# render, then the files, their layout and a few physical figures (e2e.sh,
# e2e_check.py). The whole tiny run: about 7e5 steps, 22 s of CPU.
add_test(NAME e2e.tiny
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e.sh $<TARGET_FILE:gouge>
          ${CMAKE_SOURCE_DIR}/data/scenes/tiny.toml ${CMAKE_BINARY_DIR}/test-out/e2e ${GOUGE_PYTHON})
# Renders start a private Xvfb: one such test at a time.
set_tests_properties(e2e.tiny PROPERTIES LABELS e2e RESOURCE_LOCK xvfb TIMEOUT 600)
