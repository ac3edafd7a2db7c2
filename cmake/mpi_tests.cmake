# gyrocomp_add_mpi_test(NAME name RANKS n COMMAND program args...
#                       [TIMEOUT seconds] [EXPECT_ABORT regex])
# Registers a test that runs `program` on n ranks under mpirun with
# GYROCOMP_MPIRUN_FLAGS; nothing without MPI, so callers need no guard.
# A target name as program is its built file. EXPECT_ABORT: the job must
# fail (nonzero exit) and print a line matching regex.
function(gyrocomp_add_mpi_test)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "NAME;RANKS;TIMEOUT;EXPECT_ABORT" "COMMAND")
  if(NOT GYROCOMP_HAVE_MPI)
    return()
  endif()
  if(NOT arg_NAME OR NOT arg_RANKS OR NOT arg_COMMAND)
    message(FATAL_ERROR "gyrocomp_add_mpi_test: NAME, RANKS and COMMAND are required")
  endif()
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 60)
  endif()
  list(POP_FRONT arg_COMMAND program)
  if(TARGET ${program})
    set(program $<TARGET_FILE:${program}>)
  endif()
  set(command ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${arg_RANKS} ${GYROCOMP_MPIRUN_FLAGS}
      ${MPIEXEC_PREFLAGS} ${program} ${MPIEXEC_POSTFLAGS} ${arg_COMMAND})
  if(DEFINED arg_EXPECT_ABORT)
    set(command sh ${PROJECT_SOURCE_DIR}/cmake/expect_abort.sh ${arg_EXPECT_ABORT} ${command})
  endif()
  add_test(NAME ${arg_NAME} COMMAND ${command})
  set_tests_properties(${arg_NAME} PROPERTIES
    TIMEOUT ${arg_TIMEOUT}
    PROCESSORS ${arg_RANKS}
    LABELS mpi
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endfunction()
