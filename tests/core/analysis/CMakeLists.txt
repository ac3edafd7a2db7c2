# Compaction-law fits and the elastic-compaction correction (PHYSICS.md sections 6 and 7).
set(ANALYSIS_TESTS
  compaction_fits_test
  elastic_compaction_test
  creep_slope_test
)
foreach(name ${ANALYSIS_TESTS})
  add_executable(test_core_analysis_${name} ${name}.cc)
  target_link_libraries(test_core_analysis_${name} PRIVATE gyrocomp_analysis GTest::gtest_main)
  gyrocomp_warnings(test_core_analysis_${name})
  gtest_discover_tests(test_core_analysis_${name} DISCOVERY_TIMEOUT 60)
endforeach()
