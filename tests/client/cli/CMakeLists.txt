# The gyrocomp CLI: unit tests of its parsers and printers, and the real
# binary run as a subprocess against a real in-process gyrocompd (loopback,
# a free port, a temporary SQLite file). `ctest -L client` runs them.
add_executable(test_client_cli_unit
  units_test.cc
  spec_flags_test.cc
  output_test.cc
)
target_link_libraries(test_client_cli_unit PRIVATE gyrocomp_cli_lib GTest::gmock GTest::gtest_main)
gyrocomp_warnings(test_client_cli_unit)
gtest_discover_tests(test_client_cli_unit DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS client TIMEOUT 30)

# The tests may start a daemon in-process (the CLI itself links only the API).
add_executable(test_client_cli_gyrocomp gyrocomp_test.cc)
target_include_directories(test_client_cli_gyrocomp PRIVATE
  ${PROJECT_SOURCE_DIR}/tests/server/daemon ${PROJECT_SOURCE_DIR}/tests/server)
target_link_libraries(test_client_cli_gyrocomp PRIVATE
  gyrocomp_daemon GTest::gmock GTest::gtest_main)
gyrocomp_warnings(test_client_cli_gyrocomp)
target_compile_definitions(test_client_cli_gyrocomp PRIVATE
  GYROCOMP_PATH="$<TARGET_FILE:gyrocomp>")
add_dependencies(test_client_cli_gyrocomp gyrocomp)
gtest_discover_tests(test_client_cli_gyrocomp DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS client TIMEOUT 60)
