# Tests of the SQLite store (server/store). Each test works on a real file in
# a fresh temporary directory. `ctest -L store` runs them alone.
find_package(SQLite3 REQUIRED)

# Labels for every test here: `ctest -L server` or `ctest -L store` runs a
# layer alone. (A directory property, because gtest_discover_tests splits a
# list given as PROPERTIES LABELS "a;b".)
set_property(DIRECTORY PROPERTY LABELS server store)

set(STORE_TESTS
  sqlite_db
  schema
  page_token
  jobs
  samples
  sweeps
  recovery
  concurrency
)
foreach(name ${STORE_TESTS})
  add_executable(test_server_store_${name} ${name}_test.cc)
  target_link_libraries(test_server_store_${name} PRIVATE
    gyrocomp_store SQLite::SQLite3 GTest::gmock GTest::gtest_main)
  gyrocomp_warnings(test_server_store_${name})
  # The prefix keeps the names apart from other layers' (`ctest -R '^store\.'`).
  gtest_discover_tests(test_server_store_${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "store.")
endforeach()

find_package(Threads REQUIRED)
target_link_libraries(test_server_store_concurrency PRIVATE Threads::Threads)
