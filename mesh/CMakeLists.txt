file(GLOB GOUGE_MESH_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_mesh ${GOUGE_MESH_SRC})
target_include_directories(gouge_mesh PUBLIC include)
target_link_libraries(gouge_mesh PUBLIC gouge_scene gouge_geometry PRIVATE ${VTK_LIBRARIES})
