cmake_minimum_required(VERSION 3.20)
project(gyrocomp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings are errors for our own code only; generated code gets the defaults.
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329).
set(GYROCOMP_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wno-restrict -Werror)
function(gyrocomp_warnings target)
  target_compile_options(${target} PRIVATE ${GYROCOMP_WARNINGS})
endfunction()

enable_testing()
include(cmake/mpi.cmake)
include(cmake/mpi_tests.cmake)

add_subdirectory(core)
if(GYROCOMP_HAVE_MPI)
  add_subdirectory(mpi)
endif()
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(bench)
add_subdirectory(tests)

# `cmake --install build [--prefix DIR]`: the programs, and the Python
# package (client/python/CMakeLists.txt). deploy/install.sh adds the service.
install(TARGETS gyrocompd gyrocomp-sim gyrocomp RUNTIME DESTINATION bin)
