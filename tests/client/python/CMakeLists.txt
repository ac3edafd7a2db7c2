# pytest suites of the Python client (client/python), against a real gyrocompd
# process each suite starts on loopback. One ctest test per file, so they run
# in parallel; they need the gyrocomp_python and gyrocompd targets built.
set(python_suites
  test_offline      # units, specs, errors, results and plots without a daemon
  test_jobs         # submit, watch, result, wait, cancel, list, delete, server info
  test_sweep_plot   # a sweep of a few points, and every plot of real results
  test_cli          # python3 -m gyrocomp end to end, with its exit codes
  test_resume       # watch across a daemon killed (SIGKILL) or stopped mid-job
  test_study        # the letter's study: findings on synthetic curves, the quick study end to end
  test_study_findings  # the rules that score the findings after the transient, on synthetic data
  test_study_points    # a study that accumulates: point files, resumed runs, reports without a daemon
  test_snapshots       # snapshots through the daemon, read back by VTK and ASE; the pictures
  test_lab             # the compactor-style per-gyration export of a job
  test_gradation       # a 12.5 mm Superpave blend end to end through the daemon, CLI and export
)
foreach(suite IN LISTS python_suites)
  add_test(NAME python_${suite}
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.py
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_${suite} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GYROCOMPD=$<TARGET_FILE:gyrocompd>;GYROCOMP_CLI=$<TARGET_FILE:gyrocomp>;PYTHONDONTWRITEBYTECODE=1"
    LABELS client
    TIMEOUT 150)
endforeach()

# The package as a user installs it: pip into a fresh venv that sees
# Debian's packages (no PYTHONPATH), and cmake --install into a prefix.
add_test(NAME python_package_installs
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider --noconftest ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(python_package_installs PROPERTIES
  ENVIRONMENT "GYROCOMP_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1"
  LABELS client
  TIMEOUT 150)
