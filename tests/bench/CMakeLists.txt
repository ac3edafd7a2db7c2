# pytest suites of the benchmarks' Python helpers (bench/): what they compute
# from a run, checked on constructed curves, and short real runs of
# gyrocomp-sim. They test the scripts, not the engine's speed (bench/ times;
# its results live in bench/RESULTS.md).
set(bench_suites
  accuracy_study  # bench/accuracy/accuracy_study.py: the knobs' siblings, the error window, the tables
  reach           # bench/reach.py, bench/sim_cpu.py: the baseline point's spec, CPU per stage, the reach figure
  ranks           # bench/scaling_model.py, bench/ranks_table.py: the MPI scaling model's terms, the ranks table
)
foreach(suite IN LISTS bench_suites)
  add_test(NAME bench_${suite}
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(bench_${suite} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GYROCOMP_SIM=$<TARGET_FILE:gyrocomp-sim>;PYTHONDONTWRITEBYTECODE=1"
    LABELS bench
    TIMEOUT 300)
endforeach()
