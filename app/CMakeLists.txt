# The thin `gouge` front end. Each sub-command lives in its own cmd_*.cpp.
file(GLOB GOUGE_APP_SRC CONFIGURE_DEPENDS *.cpp)
add_executable(gouge ${GOUGE_APP_SRC})
target_link_libraries(gouge PRIVATE gouge_scene gouge_geometry gouge_mesh gouge_solver
  gouge_postproc CLI11::CLI11 OpenMP::OpenMP_CXX) # OpenMP: cmd_run.cpp sets the thread count
set_target_properties(gouge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(gouge PRIVATE GOUGE_APP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
