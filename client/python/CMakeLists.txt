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
set(protos gyrocomp/v1/spec.proto gyrocomp/v1/result.proto gyrocomp/v1/service.proto)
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
