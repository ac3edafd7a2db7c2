# gyrocomp: the command-line client. It depends on the API only:
# gyrocomp_proto (messages and gRPC stubs), gRPC, protobuf and CLI11; never
# core/ or server/.
find_package(CLI11 CONFIG REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# Everything but main, so the unit tests can link the parsers and printers.
add_library(gyrocomp_cli_lib STATIC
  errors.cc
  units.cc
  json_io.cc
  spec_flags.cc
  gradation_flag.cc
  connection.cc
  format.cc
  table.cc
  progress_bar.cc
  fits_table.cc
  job_list.cc
  watch.cc
  submit_command.cc
  job_commands.cc
  result_commands.cc
  sweep_commands.cc
  server_info_command.cc
  snapshot_commands.cc
)
target_include_directories(gyrocomp_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gyrocomp_cli_lib PUBLIC gyrocomp_proto gyrocomp_snapshot_files gyrocomp_result_csv
  gyrocomp_message_json gRPC::grpc++
  protobuf::libprotobuf CLI11::CLI11)
gyrocomp_warnings(gyrocomp_cli_lib)

add_executable(gyrocomp main.cc)
target_link_libraries(gyrocomp PRIVATE gyrocomp_cli_lib)
gyrocomp_warnings(gyrocomp)
