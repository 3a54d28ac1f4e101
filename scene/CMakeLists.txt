file(GLOB GOUGE_SCENE_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_scene ${GOUGE_SCENE_SRC})
target_include_directories(gouge_scene PUBLIC include)
target_link_libraries(gouge_scene PUBLIC tomlplusplus::tomlplusplus PRIVATE gouge_geometry)
