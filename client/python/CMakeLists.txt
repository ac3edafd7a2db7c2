# The Python client package, laid out in ${CMAKE_BINARY_DIR}/python/gyrocomp:
# the sources of gyrocomp/ copied, plus the API's messages and gRPC stubs
# generated from proto/ into gyrocomp/v1/ (they import "gyrocomp.v1.spec_pb2",
# as the protos are gyrocomp/v1/*.proto). After a build:
#   PYTHONPATH=build/python /usr/bin/python3 -m gyrocomp --help
# Debian's python3-grpcio and python3-protobuf run it; no grpc_tools needed.
find_package(Protobuf REQUIRED)
find_program(GYROCOMP_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)

set(GYROCOMP_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(package_dir ${GYROCOMP_PYTHON_DIR}/gyrocomp)
set(proto_root ${PROJECT_SOURCE_DIR}/proto)

# The sources, copied one by one so an edit re-copies only that file.
file(GLOB_RECURSE python_sources CONFIGURE_DEPENDS
  RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/gyrocomp/*.py)
set(copied)
foreach(source IN LISTS python_sources)
  set(target_file ${GYROCOMP_PYTHON_DIR}/${source})
  add_custom_command(
    OUTPUT ${target_file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${source} ${target_file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source}
    COMMENT "Copying ${source} to build/python"
    VERBATIM)
  list(APPEND copied ${target_file})
endforeach()

# The messages of every proto, the gRPC stubs of the service.
set(protos gyrocomp/v1/spec.proto gyrocomp/v1/result.proto gyrocomp/v1/snapshot.proto
  gyrocomp/v1/service.proto)
set(proto_files)
set(generated)
foreach(proto IN LISTS protos)
  get_filename_component(name ${proto} NAME_WE)
  list(APPEND proto_files ${proto_root}/${proto})
  list(APPEND generated ${package_dir}/v1/${name}_pb2.py)
endforeach()
list(APPEND generated ${package_dir}/v1/service_pb2_grpc.py)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${package_dir}/v1
  COMMAND protobuf::protoc -I ${proto_root} -I ${Protobuf_INCLUDE_DIRS}
          --python_out=${GYROCOMP_PYTHON_DIR} ${protos}
  COMMAND protobuf::protoc -I ${proto_root} -I ${Protobuf_INCLUDE_DIRS}
          --plugin=protoc-gen-grpc_python=${GYROCOMP_GRPC_PYTHON_PLUGIN}
          --grpc_python_out=${GYROCOMP_PYTHON_DIR} gyrocomp/v1/service.proto
  WORKING_DIRECTORY ${proto_root}
  DEPENDS ${proto_files}
  COMMENT "Generating the Python messages and gRPC stubs of gyrocomp.v1"
  VERBATIM)

add_custom_target(gyrocomp_python ALL DEPENDS ${copied} ${generated})

# `cmake --install build` installs the package (sources and generated
# modules) where Debian's /usr/bin/python3 finds it: under the prefix's
# lib/python3.X/dist-packages (/usr/local/lib/python3.11/dist-packages for
# the default prefix). pip users: `pip install ./client/python` (pyproject.toml).
set(GYROCOMP_PYTHON "/usr/bin/python3" CACHE FILEPATH "The Python the package is installed for")
if(NOT DEFINED GYROCOMP_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${GYROCOMP_PYTHON} -c "import sys; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/dist-packages')"
    OUTPUT_VARIABLE python_site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE python_found)
  if(NOT python_found EQUAL 0)
    set(python_site lib/python3/dist-packages)
  endif()
  set(GYROCOMP_PYTHON_INSTALL_DIR ${python_site} CACHE PATH
      "Where cmake --install puts the gyrocomp package, relative to the prefix")
endif()
install(DIRECTORY ${package_dir} DESTINATION ${GYROCOMP_PYTHON_INSTALL_DIR}
        COMPONENT python PATTERN "__pycache__" EXCLUDE)
