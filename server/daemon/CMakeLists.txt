# gyrocompd: the gRPC job service over the store and core. The library holds
# everything but main, so the tests run the real server in-process.
find_package(gRPC CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

add_library(gyrocomp_daemon
  service_error.cc
  sample_proto.cc
  job_proto.cc
  job_cost.cc
  spec_check.cc
  store_files.cc
  event_hub.cc
  progress_tracker.cc
  partial_result.cc
  job_execution.cc
  snapshot_record.cc
  job_end.cc
  job_runner.cc
  remote_jobs.cc
  local_mpi.cc
  worker_service.cc
  slurm_commands.cc
  spawn_child.cc
  slurm_launcher.cc
  watch_reactor.cc
  compaction_service.cc
  decode_error_interceptor.cc
  token_auth.cc
  transport_security.cc
  json_config.cc
  daemon.cc
)
# Includers write #include "daemon/daemon.h".
target_include_directories(gyrocomp_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gyrocomp_daemon PUBLIC
  gyrocomp_spec gyrocomp_store gyrocomp_proto
  gRPC::grpc++ gRPC::grpc++_reflection spdlog::spdlog CLI11::CLI11)
target_link_libraries(gyrocomp_daemon PRIVATE nlohmann_json::nlohmann_json)
gyrocomp_warnings(gyrocomp_daemon)
target_compile_definitions(gyrocomp_daemon PRIVATE GYROCOMP_VERSION="${PROJECT_VERSION}")

add_executable(gyrocompd gyrocompd_main.cc)
target_link_libraries(gyrocompd PRIVATE gyrocomp_daemon)
gyrocomp_warnings(gyrocompd)
