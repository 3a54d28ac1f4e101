file(GLOB GOUGE_GEOMETRY_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_geometry ${GOUGE_GEOMETRY_SRC})
target_include_directories(gouge_geometry PUBLIC include PRIVATE ${GMSH_INCLUDE_DIR})
target_link_libraries(gouge_geometry PUBLIC CGAL::CGAL PRIVATE ${GMSH_LIBRARY})
