# GYROCOMP_MPI: AUTO (default: MPI where find_package finds it), ON (MPI
# required) or OFF (the serial build, as without this file). Sets
# GYROCOMP_HAVE_MPI and, with MPI, the mpirun flags every test uses.
set(GYROCOMP_MPI AUTO CACHE STRING "Build the MPI communicator and run gyrocomp-sim on several ranks: AUTO, ON or OFF")
set_property(CACHE GYROCOMP_MPI PROPERTY STRINGS AUTO ON OFF)
string(TOUPPER "${GYROCOMP_MPI}" _gyrocomp_mpi)
if(NOT _gyrocomp_mpi MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "GYROCOMP_MPI is '${GYROCOMP_MPI}': allowed AUTO, ON or OFF")
endif()

set(GYROCOMP_HAVE_MPI OFF)
if(NOT _gyrocomp_mpi STREQUAL "OFF")
  # The C API only: no deprecated C++ bindings in the headers or the link.
  set(MPI_CXX_SKIP_MPICXX ON CACHE BOOL "")
  if(_gyrocomp_mpi STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS CXX)
  else()
    find_package(MPI COMPONENTS CXX)
  endif()
  if(MPI_CXX_FOUND)
    set(GYROCOMP_HAVE_MPI ON)
  endif()
endif()
message(STATUS "gyrocomp: MPI ${GYROCOMP_HAVE_MPI} (GYROCOMP_MPI=${GYROCOMP_MPI})")

if(GYROCOMP_HAVE_MPI)
  # Open MPI in a container, as root, on fewer cores than ranks: allowed,
  # unbound (an engine rank's threads must not share one core), and shared
  # memory without the single-copy path that needs ptrace rights.
  execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE _gyrocomp_mpiexec_version
                  ERROR_QUIET TIMEOUT 10)
  if(_gyrocomp_mpiexec_version MATCHES "Open MPI|OpenRTE")
    set(_gyrocomp_mpirun_flags --oversubscribe --allow-run-as-root --bind-to none
        --mca btl self,vader --mca btl_vader_single_copy_mechanism none)
  else()
    set(_gyrocomp_mpirun_flags "")
  endif()
  set(GYROCOMP_MPIRUN_FLAGS "${_gyrocomp_mpirun_flags}" CACHE STRING
      "Flags of every mpirun the tests start (after the rank count)")
endif()
