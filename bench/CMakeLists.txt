# Benchmarks print figures; they never fail on time (docs/performance.md).
file(GLOB GOUGE_BENCH_SRC CONFIGURE_DEPENDS *.cpp)
foreach(src ${GOUGE_BENCH_SRC})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gouge_postproc gouge_mesh gouge_solver gouge_scene gouge_geometry
    Eigen3::Eigen)
  target_compile_definitions(${name} PRIVATE GOUGE_BENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    GOUGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}") # the second for the shared test helpers
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
