# gyrocomp-worker: runs the daemon's jobs on another machine (a Slurm
# compute node), leasing them over the worker port (worker.proto).
add_library(gyrocomp_worker_lib lease_client.cc)
target_include_directories(gyrocomp_worker_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gyrocomp_worker_lib PUBLIC gyrocomp_daemon)
gyrocomp_warnings(gyrocomp_worker_lib)

add_executable(gyrocomp-worker gyrocomp_worker_main.cc)
target_link_libraries(gyrocomp-worker PRIVATE gyrocomp_worker_lib)
gyrocomp_warnings(gyrocomp-worker)

# Built with MPI (GYROCOMP_MPI, mpi/), the worker runs a job over several
# ranks when mpirun or srun starts it as several (docs/cluster.md).
if(TARGET gyrocomp_mpi)
  target_link_libraries(gyrocomp-worker PRIVATE gyrocomp_mpi)
endif()
