file(GLOB GOUGE_GEOMETRY_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_geometry ${GOUGE_GEOMETRY_SRC})
target_include_directories(gouge_geometry PUBLIC include PRIVATE ${GMSH_INCLUDE_DIR})
# CGAL and gmsh are PRIVATE: no header in include/ names a CGAL or gmsh type
# (only packing.cpp and blocks.cpp use them), so their compile flags, CGAL's
# -frounding-math included, stay on this library's own compile lines.
target_link_libraries(gouge_geometry PRIVATE CGAL::CGAL ${GMSH_LIBRARY})
