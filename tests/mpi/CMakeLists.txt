# MPI (label mpi): runs on 2, 3 and 4 ranks bitwise identical to the serial
# run, resume across rank counts, refusals (identity.sh). Needs a build with
# GOUGE_MPI and an mpirun; `./run deps` installs OpenMPI.
if(GOUGE_MPI AND GOUGE_MPIEXEC)
  add_test(NAME mpi.identity
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/identity.sh $<TARGET_FILE:gouge> ${GOUGE_MPIEXEC}
            ${CMAKE_SOURCE_DIR} ${GOUGE_PYTHON} ${CMAKE_BINARY_DIR}/test-out/mpi)
  # Ranks beyond the cores make each exchange wait for the scheduler: alone
  # with nothing else, not beside the suite's other runs.
  set_tests_properties(mpi.identity PROPERTIES LABELS mpi RUN_SERIAL TRUE TIMEOUT 900)
endif()
