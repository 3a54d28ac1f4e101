# Benchmarks print figures; they never fail on time (docs/performance.md).
file(GLOB GOUGE_BENCH_SRC CONFIGURE_DEPENDS *.cpp)
foreach(src ${GOUGE_BENCH_SRC})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gouge_mesh gouge_solver gouge_scene gouge_geometry)
endforeach()
