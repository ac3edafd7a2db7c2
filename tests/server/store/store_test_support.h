// Test helpers for the store: a fresh temporary directory per test (a real
// SQLite file, never :memory:, so WAL and the file header are exercised), a
// hand-driven clock and predictable ids.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "store/job_store.h"
#include "store/sqlite_db.h"

namespace gyrocomp::server::store::testing {

class TempDir {
 public:
  TempDir() {
    std::string name = (std::filesystem::temp_directory_path() / "gyrocomp-store-XXXXXX").string();
    if (mkdtemp(name.data()) == nullptr) ADD_FAILURE() << "mkdtemp failed for " << name;
    path_ = name;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// ListJobsQuery in one expression: designated initializers that skip a
// field trip -Wmissing-field-initializers.
inline ListJobsQuery JobsQuery(int page_size, std::optional<JobState> state = std::nullopt,
                               std::optional<std::string> sweep_id = std::nullopt,
                               std::string page_token = "") {
  ListJobsQuery query;
  query.page_size = page_size;
  query.page_token = std::move(page_token);
  query.state = state;
  query.sweep_id = std::move(sweep_id);
  return query;
}

// A store on a fresh file, with a clock the test moves by hand and ids
// "job-0000", "job-0001", ... in creation order.
class StoreTest : public ::testing::Test {
 protected:
  JobStoreOptions Options() {
    JobStoreOptions options;
    options.clock = [this] { return now_ms_; };
    options.new_id = [this] {
      const std::string number = std::to_string(next_id_++);
      return id_prefix_ + std::string(4 - std::min<std::size_t>(4, number.size()), '0') + number;
    };
    return options;
  }

  std::unique_ptr<JobStore> Open() { return std::make_unique<JobStore>(path_, Options()); }

  // A job moved to RUNNING, as a worker would.
  Job StartedJob(JobStore& store, const std::string& spec = "spec") {
    const Job job = store.CreateJob("", spec).job;
    return store.TransitionJob(job.id, JobState::kQueued, JobState::kRunning);
  }

  // One value from SQL run on a second, independent connection.
  std::int64_t Query(const std::string& sql) {
    Database db(path_);
    return db.QueryInt64(sql);
  }

  TempDir dir_;
  std::string path_ = dir_.File("gyrocompd.db");
  std::int64_t now_ms_ = 1'700'000'000'000;
  int next_id_ = 0;
  std::string id_prefix_ = "job-";
};

}  // namespace gyrocomp::server::store::testing
