# The server layer: spec conversion, the JSON form, the examples in
# docs/examples, the default job, the gyratory outputs (CSV, progress,
# summary), and gyrocomp-sim run as a real process.
set(GYROCOMP_EXAMPLES_DIR ${PROJECT_SOURCE_DIR}/docs/examples)

set(SERVER_TESTS
  spec_conversion
  gradation_conversion
  spec_table
  message_json
  examples
  default_job
  gyratory_output
  gyrocomp_sim
)
foreach(name ${SERVER_TESTS})
  add_executable(test_server_${name} ${name}_test.cc)
  target_link_libraries(test_server_${name} PRIVATE gyrocomp_spec gyrocomp_result_csv gyrocomp_message_json GTest::gmock
                                                      GTest::gtest_main)
  target_compile_definitions(test_server_${name} PRIVATE
    GYROCOMP_EXAMPLES_DIR="${GYROCOMP_EXAMPLES_DIR}")
  gyrocomp_warnings(test_server_${name})
  # LABELS: `ctest -L server` runs this layer alone.
  gtest_discover_tests(test_server_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS server)
endforeach()

# The end-to-end tests run the binary itself, so it must be built first.
target_compile_definitions(test_server_gyrocomp_sim PRIVATE
  GYROCOMP_SIM_PATH="$<TARGET_FILE:gyrocomp-sim>")
add_dependencies(test_server_gyrocomp_sim gyrocomp-sim)
add_subdirectory(store)
add_subdirectory(daemon)
