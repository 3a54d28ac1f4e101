# gouge_layout: the names, units and descriptions of every dataset and
# attribute of a run directory's HDF5 files (docs/output-format.md), and the
# process-wide HDF5 policy that executables apply. Header-only; the solver
# (writer), postproc (reader) and the tests share it, so postproc never
# needs to link the solver.
add_library(gouge_layout INTERFACE)
target_include_directories(gouge_layout INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${HDF5_INCLUDE_DIRS})
target_link_libraries(gouge_layout INTERFACE ${HDF5_C_LIBRARIES})
