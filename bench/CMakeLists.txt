# Benchmarks: executables only, never registered with ctest (they time, they
# do not test). Their commands and results live in bench/RESULTS.md.
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)

# The whole-scene reference benchmark, side by side with LIGGGHTS and LAMMPS
# (bench/run_reference.sh drives all three).
add_executable(gyrocomp-bench-scene reference_scene.cc)
target_link_libraries(gyrocomp-bench-scene PRIVATE gyrocomp_core CLI11::CLI11)
gyrocomp_warnings(gyrocomp-bench-scene)
if(GYROCOMP_HAVE_MPI)
  target_link_libraries(gyrocomp-bench-scene PRIVATE gyrocomp_mpi)
endif()

# One cache line's trip between two cores (run_targets.sh prints it beside
# the two-thread figures).
add_executable(gyrocomp-core-latency core_latency.cc)
target_link_libraries(gyrocomp-core-latency PRIVATE Threads::Threads)
gyrocomp_warnings(gyrocomp-core-latency)
