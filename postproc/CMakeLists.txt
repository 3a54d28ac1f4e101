# postproc: analysis of a run (sensors.h5, frames.h5), VTU export and headless
# VTK rendering. Consumes and produces the files described in postproc/README.md.
file(GLOB GOUGE_POSTPROC_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_postproc ${GOUGE_POSTPROC_SRC})
target_include_directories(gouge_postproc PUBLIC include PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(gouge_postproc PUBLIC gouge_mesh gouge_scene gouge_layout
  PRIVATE Eigen3::Eigen ${HDF5_C_LIBRARIES} ${VTK_LIBRARIES}) # Eigen: FFT (farfield.cpp)
target_compile_definitions(gouge_postproc PRIVATE
  GOUGE_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot.py"
  GOUGE_PYTHON="${GOUGE_PYTHON}")
vtk_module_autoinit(TARGETS gouge_postproc MODULES ${VTK_LIBRARIES})
