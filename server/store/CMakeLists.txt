# gyrocomp_store: gyrocompd's SQLite storage (jobs, samples, results,
# checkpoints, sweeps). Plain C++ over opaque bytes: no protobuf, no gRPC.
# Includers write #include "store/job_store.h".
find_package(SQLite3 REQUIRED)

add_library(gyrocomp_store
  bounded_text.cc
  sqlite_db.cc
  schema.cc
  page_token.cc
  job_state.cc
  job_store.cc
)
target_include_directories(gyrocomp_store PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_link_libraries(gyrocomp_store PRIVATE SQLite::SQLite3)
gyrocomp_warnings(gyrocomp_store)
