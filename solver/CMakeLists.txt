file(GLOB GOUGE_SOLVER_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_solver ${GOUGE_SOLVER_SRC})
target_include_directories(gouge_solver PUBLIC include PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(gouge_solver PUBLIC gouge_mesh_core gouge_scene
  PRIVATE gouge_mesh OpenMP::OpenMP_CXX Eigen3::Eigen ${HDF5_C_LIBRARIES}) # gouge_mesh: bench.cpp's build_mesh
