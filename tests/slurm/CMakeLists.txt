# gyrocompd --slurm against a real one-node Slurm cluster that each test
# process starts and stops (slurm_cluster.sh, as root); skipped, saying why,
# where Slurm is not installed. One cluster at a time: RESOURCE_LOCK.
add_executable(test_slurm slurm_test.cc)
target_include_directories(test_slurm PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/daemon)
target_link_libraries(test_slurm PRIVATE gyrocomp_daemon GTest::gmock GTest::gtest)
gyrocomp_warnings(test_slurm)
target_compile_definitions(test_slurm PRIVATE
  GYROCOMPD_PATH="$<TARGET_FILE:gyrocompd>"
  GYROCOMP_WORKER_PATH="$<TARGET_FILE:gyrocomp-worker>"
  GYROCOMP_PATH="$<TARGET_FILE:gyrocomp>"
  GYROCOMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_slurm gyrocompd gyrocomp-worker gyrocomp)
target_link_libraries(test_slurm PRIVATE GTest::gtest_main)
gtest_discover_tests(test_slurm DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slurm TIMEOUT 300 RESOURCE_LOCK slurm_cluster)
if(TARGET gyrocomp_mpi)
  # The worker runs jobs of several ranks: the test of a 2-rank job runs.
  target_compile_definitions(test_slurm PRIVATE GYROCOMP_HAVE_MPI=1)
endif()
