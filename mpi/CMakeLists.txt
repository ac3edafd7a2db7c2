# The engine's Communicator over MPI (GYROCOMP_MPI, top-level CMakeLists).
# Whoever links it gets GYROCOMP_HAVE_MPI=1.
add_library(gyrocomp_mpi mpi_communicator.cc)
target_include_directories(gyrocomp_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gyrocomp_mpi PUBLIC gyrocomp_core MPI::MPI_CXX)
target_compile_definitions(gyrocomp_mpi PUBLIC GYROCOMP_HAVE_MPI=1)
gyrocomp_warnings(gyrocomp_mpi)
