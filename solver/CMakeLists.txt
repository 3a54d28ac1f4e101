file(GLOB GOUGE_SOLVER_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_solver ${GOUGE_SOLVER_SRC})
target_include_directories(gouge_solver PUBLIC include PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(gouge_solver PUBLIC gouge_mesh gouge_scene gouge_layout OpenMP::OpenMP_CXX
  PRIVATE Eigen3::Eigen ${HDF5_C_LIBRARIES})
