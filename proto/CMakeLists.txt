# The API messages (package gyrocomp.v1) as a C++ library. Generated headers
# are included as "gyrocomp/v1/<name>.pb.h".
find_package(Protobuf REQUIRED)

# Every .proto of the API. A later service.proto is added to this list and
# the list generated a second time by the gRPC plugin, into the same target
# (tried with gRPC 1.51; message-only files get empty .grpc.pb files):
#   find_package(gRPC CONFIG REQUIRED)
#   protobuf_generate(TARGET gyrocomp_proto LANGUAGE grpc
#     GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
#     PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
#   target_link_libraries(gyrocomp_proto PUBLIC gRPC::grpc++)
set(GYROCOMP_PROTOS
  gyrocomp/v1/spec.proto
  gyrocomp/v1/result.proto
  gyrocomp/v1/snapshot.proto
  gyrocomp/v1/service.proto
  gyrocomp/v1/worker.proto
)

add_library(gyrocomp_proto ${GYROCOMP_PROTOS})
# Paths are relative to this folder, so imports read "gyrocomp/v1/spec.proto"
# and outputs land in ${CMAKE_CURRENT_BINARY_DIR}/gyrocomp/v1/.
protobuf_generate(TARGET gyrocomp_proto LANGUAGE cpp)
# SYSTEM: generated code is not ours, so our -Werror flags do not apply to
# its inline functions where our sources include it.
target_include_directories(gyrocomp_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gyrocomp_proto PUBLIC protobuf::libprotobuf)
target_compile_features(gyrocomp_proto PUBLIC cxx_std_20)

# The gRPC stubs of service.proto, into the same target (message-only files
# get empty .grpc.pb files).
find_package(gRPC CONFIG REQUIRED)
protobuf_generate(TARGET gyrocomp_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
target_link_libraries(gyrocomp_proto PUBLIC gRPC::grpc++)

# Snapshot files (VTK XML for ParaView, LAMMPS dump for OVITO) from the API's
# Snapshot message: used by gyrocomp-sim and by the CLI, which sees only the API.
add_library(gyrocomp_snapshot_files io/snapshot_files.cc)
target_include_directories(gyrocomp_snapshot_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gyrocomp_snapshot_files PUBLIC gyrocomp_proto)
gyrocomp_warnings(gyrocomp_snapshot_files)

# A result's tables as CSV, from the API's message: one writer for the CLI
# and gyrocomp-sim.
add_library(gyrocomp_result_csv io/result_csv.cc)
target_include_directories(gyrocomp_result_csv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gyrocomp_result_csv PUBLIC gyrocomp_proto)
gyrocomp_warnings(gyrocomp_result_csv)

# The messages' JSON form (parse strictly, print with the proto field
# names): one parser and printer for the CLI and gyrocomp-sim.
add_library(gyrocomp_message_json io/message_json.cc)
target_include_directories(gyrocomp_message_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gyrocomp_message_json PUBLIC gyrocomp_proto)
gyrocomp_warnings(gyrocomp_message_json)
