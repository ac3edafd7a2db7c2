# The MPI communicator under mpirun (only with GYROCOMP_HAVE_MPI).
add_executable(test_mpi_communicator mpi_communicator_test.cc)
target_include_directories(test_mpi_communicator PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(test_mpi_communicator PRIVATE gyrocomp_mpi)
gyrocomp_warnings(test_mpi_communicator)

gyrocomp_add_mpi_test(NAME test_mpi_communicator_2_ranks RANKS 2 COMMAND test_mpi_communicator 2)
gyrocomp_add_mpi_test(NAME test_mpi_communicator_3_ranks RANKS 3 COMMAND test_mpi_communicator 3)
gyrocomp_add_mpi_test(NAME test_mpi_communicator_abort RANKS 2 COMMAND test_mpi_communicator --abort
                      EXPECT_ABORT "rank 1 of 2 ends the job: rank 1 aborts on purpose")
# Without a launcher the program must not think it is one of several.
add_test(NAME test_mpi_communicator_serial COMMAND test_mpi_communicator --serial)
set_tests_properties(test_mpi_communicator_serial PROPERTIES TIMEOUT 10 LABELS mpi)

# gyrocomp-sim on 1 and 2 ranks: one writer, the same exit code everywhere,
# and two ranks of two threads as one rank of two.
add_test(NAME test_mpi_gyrocomp_sim_ranks
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/gyrocomp_sim_ranks_test.sh $<TARGET_FILE:gyrocomp-sim>
          ${PROJECT_SOURCE_DIR}/docs/examples ${MPIEXEC_EXECUTABLE} ${GYROCOMP_MPIRUN_FLAGS})
set_tests_properties(test_mpi_gyrocomp_sim_ranks PROPERTIES
  TIMEOUT 180 PROCESSORS 2 LABELS mpi
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# The engine split over MPI ranks gives one rank's bits (docs/parallel.md).
add_executable(test_mpi_split_scene split_scene_test.cc)
target_include_directories(test_mpi_split_scene PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(test_mpi_split_scene PRIVATE gyrocomp_mpi)
gyrocomp_warnings(test_mpi_split_scene)
gyrocomp_add_mpi_test(NAME test_mpi_split_scene_2_ranks RANKS 2 COMMAND test_mpi_split_scene 2 TIMEOUT 120)
# Two threads per rank against one rank of two threads: the columns.
gyrocomp_add_mpi_test(NAME test_mpi_split_scene_2_ranks_2_threads RANKS 2
                      COMMAND test_mpi_split_scene 2 2 TIMEOUT 180)
# Three ranks on two cores would spin for each other's messages (MPI polls
# while it waits): domain_test.cc runs three ranks as threads instead.
