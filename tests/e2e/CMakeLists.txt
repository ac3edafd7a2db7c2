# End to end: the README's first command (deploy/quickstart.sh) at its
# smallest setting, with the real daemon, CLI and Python client.
add_test(NAME quickstart_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/quickstart_test.sh ${CMAKE_BINARY_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(quickstart_quick PROPERTIES LABELS e2e TIMEOUT 180)
