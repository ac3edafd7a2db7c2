# End to end: the README's first command (deploy/quickstart.sh) at its
# smallest setting, with the real daemon, CLI and Python client.
add_test(NAME quickstart_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/quickstart_test.sh ${CMAKE_BINARY_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(quickstart_quick PROPERTIES LABELS e2e TIMEOUT 180)

# The default job itself (a few minutes): both stages, both phis, fits that
# say what they can (tests/e2e/default_job_test.py states the thresholds).
add_test(NAME default_job_shows_both_stages
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/default_job_test.py
          $<TARGET_FILE:gyrocomp-sim>)
set_tests_properties(default_job_shows_both_stages PROPERTIES LABELS e2e TIMEOUT 900)
