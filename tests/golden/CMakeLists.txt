# Golden-file regression tier (tests/golden/README.md): law configurations and
# short runs against data/golden/*.json. golden_tool also regenerates the files
# (tests/golden/regen.sh, `./run golden`).
add_executable(golden_tool golden_tool.cpp golden.cpp)
target_link_libraries(golden_tool PRIVATE gouge_solver gouge_mesh gouge_scene OpenMP::OpenMP_CXX)
target_compile_definitions(golden_tool PRIVATE GOUGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

set(GOLDEN_DIR ${CMAKE_SOURCE_DIR}/data/golden)
set(GOLDEN_TOOL $<TARGET_FILE:golden_tool>)

add_test(NAME golden.laws
  COMMAND ${GOLDEN_TOOL} --compare ${GOLDEN_DIR} --only cst --only contact --only damping
          --only friction)
set_tests_properties(golden.laws PROPERTIES LABELS golden)

# Each run at 1 thread and at 2: the solver claims bitwise identical results at
# any thread count, and both are held to the same checksum.
foreach(run tiny tiny_contact collision incline)
  foreach(nt 1 2)
    set(name golden.run.${run})
    if(nt GREATER 1)
      set(name golden.run.${run}.threads${nt})
    endif()
    add_test(NAME ${name} COMMAND ${GOLDEN_TOOL} --compare ${GOLDEN_DIR} --only run_${run}
             --threads ${nt})
    # passive waiting: on a loaded 2-core machine (ctest -j2) spinning threads
    # slow the 2-thread runs ten-fold; the results do not depend on it
    set_tests_properties(${name} PROPERTIES LABELS golden ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
  endforeach()
endforeach()

# The comparison itself must be able to fail: a perturbed copy of a golden file
# must give exit 1 naming the value, a missing or corrupt one exit 2.
add_test(NAME golden.selftest
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/selftest.sh ${GOLDEN_TOOL} ${GOLDEN_DIR}
          ${CMAKE_BINARY_DIR}/test-out/golden-selftest ${GOUGE_PYTHON})
set_tests_properties(golden.selftest PROPERTIES LABELS golden)
