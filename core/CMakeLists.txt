# The DEM engine. Depends on nothing outside the standard library (Eigen
# arrives with the analysis module); no gRPC, protobuf or SQLite here.
add_library(gyrocomp_core
  src/material.cc
  src/random.cc
  src/particles.cc
  src/restitution.cc
  src/hertz_mindlin.cc
  src/lubrication.cc
  src/walls.cc
  src/neighbor_list.cc
  src/integrator.cc
  src/timestep.cc
  src/insertion.cc
  src/simulation.cc
  src/simulation_state.cc
  src/thread_team.cc
  src/pair_forces.cc
  src/pair_forces_vector.cc
  src/wall_candidates.cc
  src/wall_forces.cc
  src/guards.cc
  src/observables.cc
  src/free_scene.cc
  src/validation.cc
  src/gyratory_fields.cc
  src/force_histogram.cc
  src/core_region.cc
  src/gyratory_scene.cc
  src/snapshot.cc
)
target_include_directories(gyrocomp_core PUBLIC include)
# The vector pair loop must do each lane's arithmetic exactly as the scalar
# loop does: no multiply-adds fused where AVX-512 would allow them.
set_source_files_properties(src/pair_forces_vector.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_features(gyrocomp_core PUBLIC cxx_std_20)
find_package(Threads REQUIRED)
target_link_libraries(gyrocomp_core PUBLIC Threads::Threads)
gyrocomp_warnings(gyrocomp_core)
add_subdirectory(analysis)
