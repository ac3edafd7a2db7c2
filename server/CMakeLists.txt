# Conversion between the API messages and core's structs (the spec's field
# table), the default job and the gyratory outputs (progress, summary):
# shared by gyrocomp-sim and the daemon. The messages' JSON form and a
# result's CSV tables are proto/io's, shared with the CLI.
add_library(gyrocomp_spec
  gyratory_proto_fields.cc
  spec_conversion.cc
  gradation_conversion.cc
  default_job.cc
  gyratory_output.cc
  snapshot_proto.cc
)
target_include_directories(gyrocomp_spec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gyrocomp_spec PUBLIC gyrocomp_core gyrocomp_analysis gyrocomp_proto)
gyrocomp_warnings(gyrocomp_spec)

# gyrocomp-sim: one job, locally, without a daemon.
find_package(CLI11 CONFIG REQUIRED)
add_executable(gyrocomp-sim gyrocomp_sim_main.cc)
target_link_libraries(gyrocomp-sim PRIVATE gyrocomp_spec gyrocomp_snapshot_files gyrocomp_result_csv
                                           gyrocomp_message_json
                                           CLI11::CLI11)
if(GYROCOMP_HAVE_MPI)
  # Under mpirun or srun the ranks run one job together.
  target_link_libraries(gyrocomp-sim PRIVATE gyrocomp_mpi)
endif()
gyrocomp_warnings(gyrocomp-sim)
add_subdirectory(store)
add_subdirectory(daemon)
add_subdirectory(worker)
