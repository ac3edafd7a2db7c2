# gyrocompd in-process: the real server on 127.0.0.1 (a free port), a
# temporary SQLite file and a real gRPC client.
set(DAEMON_TESTS
  service
  watch
  resume
  progress
  security
  partial_result
  gyrocompd
  sweep_run
  admission
  store_fault
  hardening
)
foreach(name ${DAEMON_TESTS})
  add_executable(test_server_daemon_${name} ${name}_test.cc)
  target_link_libraries(test_server_daemon_${name} PRIVATE
    gyrocomp_daemon GTest::gmock GTest::gtest_main)
  gyrocomp_warnings(test_server_daemon_${name})
  gtest_discover_tests(test_server_daemon_${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS server TIMEOUT 60)
endforeach()

# The lease protocol with the worker's own client code (no Slurm).
add_executable(test_server_daemon_lease lease_test.cc)
target_link_libraries(test_server_daemon_lease PRIVATE
  gyrocomp_worker_lib GTest::gmock GTest::gtest_main)
gyrocomp_warnings(test_server_daemon_lease)
gtest_discover_tests(test_server_daemon_lease DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS server TIMEOUT 120)

# The process tests run the binary itself, so it must be built first.
target_compile_definitions(test_server_daemon_gyrocompd PRIVATE
  GYROCOMPD_PATH="$<TARGET_FILE:gyrocompd>")
add_dependencies(test_server_daemon_gyrocompd gyrocompd)

# The soak test: kill -9 cycles of a real gyrocompd (about 20 s; label soak).
add_executable(test_server_daemon_soak soak_test.cc)
target_link_libraries(test_server_daemon_soak PRIVATE gyrocomp_daemon GTest::gmock GTest::gtest_main)
gyrocomp_warnings(test_server_daemon_soak)
target_compile_definitions(test_server_daemon_soak PRIVATE GYROCOMPD_PATH="$<TARGET_FILE:gyrocompd>")
add_dependencies(test_server_daemon_soak gyrocompd)
# One label only: gtest_discover_tests splits a list of labels.
gtest_discover_tests(test_server_daemon_soak DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS soak TIMEOUT 150)

# JobSpec.ranks: validation, the effective spec, leases by ranks (no MPI).
add_executable(test_server_daemon_ranks ranks_test.cc)
target_link_libraries(test_server_daemon_ranks PRIVATE
  gyrocomp_worker_lib GTest::gmock GTest::gtest_main)
gyrocomp_warnings(test_server_daemon_ranks)
gtest_discover_tests(test_server_daemon_ranks DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS server TIMEOUT 120)

# Jobs of 2 ranks through real mpirun and gyrocomp-worker: only where the
# build has MPI (GYROCOMP_MPI found it) and mpirun runs.
if(TARGET gyrocomp_mpi)
  add_executable(test_server_daemon_mpi_ranks mpi_ranks_test.cc)
  target_link_libraries(test_server_daemon_mpi_ranks PRIVATE
    gyrocomp_daemon GTest::gmock GTest::gtest_main)
  gyrocomp_warnings(test_server_daemon_mpi_ranks)
  target_compile_definitions(test_server_daemon_mpi_ranks PRIVATE
    GYROCOMP_WORKER_PATH="$<TARGET_FILE:gyrocomp-worker>")
  add_dependencies(test_server_daemon_mpi_ranks gyrocomp-worker)
  gtest_discover_tests(test_server_daemon_mpi_ranks DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "server" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
