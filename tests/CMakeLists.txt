# Tests are named and labelled by kind: unit, verification, stability, golden, e2e.
find_package(Catch2 2 REQUIRED)
include(Catch)
add_library(gouge_test_main STATIC test_main.cpp)
target_link_libraries(gouge_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(gouge_test_main PUBLIC
  GOUGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GOUGE_BINARY_DIR="${CMAKE_BINARY_DIR}"
  GOUGE_PYTHON="${GOUGE_PYTHON}")

foreach(sub scene geometry mesh solver farfield postproc cli verification stability golden e2e fuzz mpi)
  file(GLOB sub_sources ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/*.sh)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt AND sub_sources)
    add_subdirectory(${sub})
  endif()
endforeach()
