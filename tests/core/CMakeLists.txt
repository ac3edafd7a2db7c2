# Physics verification of the engine: every force law and wall against an
# analytic result, plus the neighbour list, guards, validation and determinism.
set(CORE_TESTS
  hertz_impact_test
  restitution_test
  oblique_impact_test
  walls_test
  servo_plate_test
  lubrication_test
  lubrication_single_test
  neighbor_list_test
  determinism_test
  guards_test
  validation_test
  insertion_test
  gradation_test
  timestep_test
  gyratory_scene_test
  threads_test
  vector_kernel_test
  integrator_test
  core_region_test
  snapshot_test
  rolling_resistance_test
  wall_system_test
  local_communicator_test
  domain_test
  domain_threads_test
)
foreach(name ${CORE_TESTS})
  add_executable(test_core_${name} ${name}.cc)
  target_link_libraries(test_core_${name} PRIVATE gyrocomp_core gyrocomp_analysis GTest::gtest_main)
  target_compile_definitions(test_core_${name} PRIVATE
    GYROCOMP_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
  gyrocomp_warnings(test_core_${name})
  if(name STREQUAL "gyratory_scene_test")
    # One process: its tests share one run of the tiny protocol (a static),
    # which per-test processes would repeat for every test.
    add_test(NAME test_core_${name} COMMAND test_core_${name})
  else()
    gtest_discover_tests(test_core_${name} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# core/ must stay free of the service's dependencies (DESIGN.md, STYLE.md habit 3).
add_test(NAME core_has_no_grpc_protobuf_or_sqlite_includes
  COMMAND sh -c "! grep -rnE '#include *[<\"](grpc|grpcpp|google/protobuf|sqlite3)' '${PROJECT_SOURCE_DIR}/core'")
add_subdirectory(analysis)

# Stability stress tests (issue 6, item 4): the letter's extremes and too-large
# steps at a small size, stable or stopped by a guard (`ctest -L core`).
add_executable(test_core_stability_test stability_test.cc)
target_link_libraries(test_core_stability_test PRIVATE gyrocomp_core gyrocomp_analysis GTest::gtest_main)
gyrocomp_warnings(test_core_stability_test)
gtest_discover_tests(test_core_stability_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
