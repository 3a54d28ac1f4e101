# Fuzz targets (README.md here): one LLVMFuzzerTestOneInput per source.
#   GOUGE_FUZZ=ON (clang): libFuzzer executables fuzz_<target>, built by
#     `./run fuzz SECONDS` into build-fuzz/.
#   otherwise (the normal build): the same sources with replay_main.cpp, and
#     a ctest case per target that replays the seed corpus and every
#     regression input, so the targets keep compiling and each defect the
#     fuzzers found stays fixed.
set(GOUGE_FUZZ_TARGETS scene msh h5layout)
set(GOUGE_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

if(GOUGE_FUZZ)
  # The project's own sources, compiled straight into small libraries: the
  # stage libraries would drag in CGAL and gmsh (geometry/), which none of
  # the fuzzed code uses and which take minutes to compile on two cores.
  set(src ${CMAKE_SOURCE_DIR})
  file(GLOB fuzz_scene_src CONFIGURE_DEPENDS ${src}/scene/src/*.cpp)
  add_library(gouge_fuzz_scene STATIC ${fuzz_scene_src} ${src}/geometry/src/disk.cpp)
  target_include_directories(gouge_fuzz_scene PUBLIC ${src}/scene/include
    PRIVATE ${src}/geometry/include)
  target_link_libraries(gouge_fuzz_scene PUBLIC tomlplusplus::tomlplusplus)

  # The light mesh library (gouge_mesh_core: msh reader and writer, atomic
  # writer, provenance) has no heavy dependency, so it is linked as it is;
  # of the builder library only quality.cpp is fuzzed.
  add_library(gouge_fuzz_mesh STATIC ${src}/mesh/src/quality.cpp)
  target_link_libraries(gouge_fuzz_mesh PUBLIC gouge_mesh_core)

  file(GLOB fuzz_postproc_src CONFIGURE_DEPENDS ${src}/postproc/src/*.cpp)
  # postproc writes its files through the mesh stage's atomic and VTU writers.
  add_library(gouge_fuzz_postproc STATIC ${fuzz_postproc_src} ${src}/mesh/src/vtu.cpp)
  target_include_directories(gouge_fuzz_postproc PUBLIC ${src}/postproc/include
    ${src}/mesh/include PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(gouge_fuzz_postproc PUBLIC gouge_fuzz_scene gouge_mesh_core gouge_layout
    PRIVATE ${HDF5_C_LIBRARIES} ${VTK_LIBRARIES})
  target_compile_definitions(gouge_fuzz_postproc PRIVATE
    GOUGE_PLOT_SCRIPT="${src}/postproc/plot.py" GOUGE_PYTHON="${GOUGE_PYTHON}")
  vtk_module_autoinit(TARGETS gouge_fuzz_postproc MODULES ${VTK_LIBRARIES})
  set(lib_scene gouge_fuzz_scene)
  set(lib_msh gouge_fuzz_mesh)
  set(lib_h5layout gouge_fuzz_postproc)
else()
  set(lib_scene gouge_scene)
  set(lib_msh gouge_mesh)
  set(lib_h5layout gouge_postproc)
endif()

foreach(t ${GOUGE_FUZZ_TARGETS})
  if(GOUGE_FUZZ)
    set(exe fuzz_${t})
    add_executable(${exe} fuzz_${t}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_replay_${t})
    add_executable(${exe} fuzz_${t}.cpp replay_main.cpp)
    add_test(NAME fuzz.replay.${t}
      COMMAND ${exe} ${GOUGE_FUZZ_DIR}/corpus/${t} ${GOUGE_FUZZ_DIR}/regressions/${t})
    set_tests_properties(fuzz.replay.${t} PROPERTIES LABELS unit)
  endif()
  target_link_libraries(${exe} PRIVATE ${lib_${t}})
  if(t STREQUAL "h5layout")
    # The recipe writes its files with the HDF5 C API.
    target_include_directories(${exe} PRIVATE ${HDF5_INCLUDE_DIRS})
    target_link_libraries(${exe} PRIVATE ${HDF5_C_LIBRARIES})
  endif()
endforeach()
