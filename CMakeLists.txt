# gouge: FDEM laboratory for sheared granular fault gouge (Gao et al., PRL 2019).
cmake_minimum_required(VERSION 3.20)
project(gouge VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Bitwise-reproducible floating point: no -ffast-math, no FMA contraction that
# could differ between code paths.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)

# Debug builds check: assert() is on (no NDEBUG) and libstdc++ checks every
# std::vector/array index (_GLIBCXX_ASSERTIONS; no ABI change, unlike
# _GLIBCXX_DEBUG, so the Debian libraries still link). Release is unchanged.
add_compile_definitions($<$<CONFIG:Debug>:_GLIBCXX_ASSERTIONS>)

# Sanitizers (`./run sanitize` builds build-asan/ with address,undefined):
# every error aborts the process, so a test that trips one fails. gcc's
# "undefined" leaves out float-divide-by-zero, and so do we: IEEE 754 defines
# it (inf or NaN), and a non-finite state is the solver's to detect and report
# as a blow-up, not an error in itself. libgomp runs unchanged under ASan.
set(GOUGE_SANITIZE "" CACHE STRING
  "comma-separated -fsanitize= list for every target, e.g. address,undefined (empty = off)")

# libFuzzer targets of tests/fuzz (`./run fuzz SECONDS` builds build-fuzz/
# with this on): clang only, and every library instrumented for the fuzzer
# and for address,undefined unless GOUGE_SANITIZE says otherwise.
option(GOUGE_FUZZ "build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(GOUGE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GOUGE_FUZZ=ON needs clang (CC=clang CXX=clang++): libFuzzer is part of "
      "clang; this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT GOUGE_SANITIZE)
    set(GOUGE_SANITIZE "fuzzer-no-link,address,undefined")
  endif()
endif()
if(GOUGE_SANITIZE)
  add_compile_options(-fsanitize=${GOUGE_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${GOUGE_SANITIZE})
endif()

# Before any find_package: CGAL's CGAL_add_test.cmake declares BUILD_TESTING
# with a default of OFF, which would silently drop the whole test tree.
include(CTest)

# Order matters: Eigen's own config before CGAL's FindEigen3 shadows it
# (shared/docs/platform.md).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
set(HDF5_PREFER_PARALLEL FALSE)
find_package(HDF5 REQUIRED COMPONENTS C HL) # HL: dimension scales (H5DS) on sensors.h5
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel IOXML IOImage RenderingCore RenderingOpenGL2
  RenderingAnnotation RenderingFreeType InteractionStyle)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# MPI (README.md, "Running on a cluster"): `mpirun -np K gouge run` shares
# each step among K ranks, bitwise identical to one. OFF builds the same
# gouge without it (one rank).
option(GOUGE_MPI "build with MPI (Debian: libopenmpi-dev openmpi-bin)" ON)
if(GOUGE_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "GOUGE_MPI=ON but no MPI was found: install libopenmpi-dev and "
      "openmpi-bin (./run deps does), or configure with -DGOUGE_MPI=OFF for a build without it")
  endif()
  find_program(GOUGE_MPIEXEC NAMES mpirun mpiexec)
endif()
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# Debian's own interpreter sees python3-meshio/h5py; the one first on PATH may not.
if(EXISTS /usr/bin/python3)
  set(GOUGE_PYTHON /usr/bin/python3)
else()
  set(GOUGE_PYTHON ${Python3_EXECUTABLE})
endif()

add_subdirectory(scene)
add_subdirectory(geometry)
add_subdirectory(mesh)
add_subdirectory(layout)
add_subdirectory(solver)
add_subdirectory(postproc)
add_subdirectory(app)
add_subdirectory(bench)


if(BUILD_TESTING)
  add_subdirectory(tests)
elseif(GOUGE_FUZZ)
  add_subdirectory(tests/fuzz ${CMAKE_BINARY_DIR}/fuzz)
endif()

# Formatting: `format` rewrites the tracked sources in place; `format-check`
# (run first by `./run test`) fails listing the files that differ.
find_program(GOUGE_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(GOUGE_CLANG_FORMAT)
  add_custom_target(format
    COMMAND sh -c "git ls-files '*.cpp' '*.hpp' | xargs ${GOUGE_CLANG_FORMAT} -i"
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    COMMENT "clang-format over the tracked sources" VERBATIM)
  add_custom_target(format-check
    COMMAND bash ${CMAKE_SOURCE_DIR}/tests/format_check.sh ${GOUGE_CLANG_FORMAT}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    COMMENT "format-check: tracked sources against .clang-format")
endif()
