file(GLOB GOUGE_SOLVER_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(gouge_solver ${GOUGE_SOLVER_SRC})
target_include_directories(gouge_solver PUBLIC include PRIVATE ${HDF5_INCLUDE_DIRS})
# OpenMP is PUBLIC: contact_law.hpp's templated pair loop (instantiated in the
# code that registers a law) is an orphaned `omp for`, which must be compiled
# with OpenMP wherever it is instantiated, or each thread would run all of it.
target_link_libraries(gouge_solver PUBLIC gouge_mesh_core gouge_scene gouge_layout OpenMP::OpenMP_CXX
  PRIVATE Eigen3::Eigen ${HDF5_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
# The build's identity in a checkpoint (checkpoint.cpp) names the version.
target_compile_definitions(gouge_solver PRIVATE GOUGE_VERSION="${PROJECT_VERSION}")
if(GOUGE_MPI)
  # PRIVATE: only comm.cpp includes mpi.h; the solver's users see Comm.
  target_link_libraries(gouge_solver PRIVATE MPI::MPI_CXX)
  target_compile_definitions(gouge_solver PRIVATE GOUGE_HAVE_MPI)
endif()
# solver.cpp and contact.cpp use GCC vector types (src/simd.hpp) inside
# target_clones bodies; they never cross a call, so the baseline clone's note
# that an AVX vector argument would change the calling convention (-Wpsabi)
# does not apply.
set_source_files_properties(src/solver.cpp src/contact.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
