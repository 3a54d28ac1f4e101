file(GLOB GOUGE_POSTPROC_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_postproc ${GOUGE_POSTPROC_SRC})
target_include_directories(gouge_postproc PUBLIC include)
target_link_libraries(gouge_postproc PUBLIC gouge_mesh)
