find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(core)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(e2e)
add_subdirectory(slurm)
add_subdirectory(bench)
if(GYROCOMP_HAVE_MPI)
  add_subdirectory(mpi)
endif()

# A clone stands on its own: no file outside tests/ points into the working
# notes beside the checkout (../shared: its docs, benchmarks and seeds).
add_test(NAME repository_stands_alone
  COMMAND sh -c "! grep -rnIE '(\\.\\./shared|shared/(docs|bench|seeds))|PHYSICS\\.md|DESIGN\\.md|STYLE\\.md' --exclude-dir=tests --exclude-dir=.git --exclude-dir='build*' --exclude-dir=node_modules '${PROJECT_SOURCE_DIR}'")
