# Two libraries, so that a stage links only what its data needs (mesh/README.md):
#   gouge_mesh_core  the Mesh type and its files: mesh.msh reader and writer,
#                    the atomic file writer, the provenance text and hash.
#                    Standard library only: the solver and every reader of
#                    mesh.msh link it without gmsh, CGAL or VTK.
#   gouge_mesh       the builders: scene to Mesh (gmsh blocks, CGAL packing,
#                    disks), the shape key, estimates, quality, and the four
#                    output files (mesh.vtu through VTK).
# Sources are listed, not globbed: a new file has to choose its library.
add_library(gouge_mesh_core src/msh.cpp src/atomic.cpp src/provenance.cpp)
target_include_directories(gouge_mesh_core PUBLIC include)

add_library(gouge_mesh src/build.cpp src/shape.cpp src/estimate.cpp src/quality.cpp
  src/outputs.cpp src/vtu.cpp)
target_include_directories(gouge_mesh PUBLIC include)
target_link_libraries(gouge_mesh PUBLIC gouge_mesh_core gouge_scene gouge_geometry
  PRIVATE ${VTK_LIBRARIES})
