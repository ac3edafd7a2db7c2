# The DEM engine. Depends on nothing outside the standard library (Eigen
# arrives with the analysis module); no gRPC, protobuf or SQLite here.
add_library(gyrocomp_core
  # The engine: the step, its state and the force pass that drives the rest.
  engine/simulation.cc
  engine/simulation_state.cc
  engine/pair_forces.cc
  engine/wall_forces.cc
  engine/contact_model_pass.cc
  # A scene split over ranks: its layout, step, rebuild and whole view.
  engine/domain_layout.cc
  engine/domain_step.cc
  engine/domain_migration.cc
  engine/domain_whole.cc
  engine/domain_threads.cc
  engine/particles.cc
  engine/guards.cc
  engine/random.cc
  # Contact laws and models (Hertz-Mindlin, lubrication, rolling resistance).
  contact/material.cc
  contact/restitution.cc
  contact/hertz_mindlin.cc
  contact/lubrication.cc
  contact/contact_models.cc
  contact/rolling_resistance.cc
  # The pair and wall laws in SIMD lanes.
  kernels/pair_forces_vector.cc
  walls/walls.cc
  walls/wall_system.cc
  walls/wall_candidates.cc
  neighbor/neighbor_list.cc
  neighbor/contact_histories.cc
  integrate/integrator.cc
  integrate/timestep.cc
  parallel/thread_team.cc
  parallel/local_communicator.cc
  # Scenes built on the engine, and the checks of their specs.
  scenes/insertion.cc
  scenes/gradation.cc
  scenes/gradation_validation.cc
  scenes/free_scene.cc
  scenes/gyratory_scene.cc
  scenes/compactor_stages.cc
  scenes/compactor_output.cc
  scenes/compactor_checkpoint.cc
  scenes/validation.cc
  scenes/gyratory_fields.cc
  # What is measured of a running engine.
  measure/observables.cc
  measure/force_histogram.cc
  measure/core_region.cc
  measure/snapshot.cc
)
# include/: the engine's interface. The folders' own headers, internal to
# the engine, are included by their folder ("parallel/block_claims.h"); the
# tests reach them the same way.
target_include_directories(gyrocomp_core PUBLIC include ${CMAKE_CURRENT_SOURCE_DIR})
# The vector pair loop must do each lane's arithmetic exactly as the scalar
# loop does: no multiply-adds fused where AVX-512 would allow them.
set_source_files_properties(kernels/pair_forces_vector.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_features(gyrocomp_core PUBLIC cxx_std_20)
find_package(Threads REQUIRED)
target_link_libraries(gyrocomp_core PUBLIC Threads::Threads)
gyrocomp_warnings(gyrocomp_core)
add_subdirectory(analysis)
