# Geometry stage unit tests: one executable from every *.cpp here.
file(GLOB GOUGE_TEST_GEOMETRY_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_geometry ${GOUGE_TEST_GEOMETRY_SRC})
# The gmsh-session test calls gmsh directly.
target_link_libraries(test_geometry PRIVATE gouge_geometry gouge_test_main ${GMSH_LIBRARY})
catch_discover_tests(test_geometry PROPERTIES LABELS unit)
