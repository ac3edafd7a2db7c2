// Threads: writers appending samples while a reader reads them, on separate
// connections to one file (WAL: the reader never waits for the writers, and
// writers take turns within the busy timeout), and on one shared JobStore
// (its mutex serializes them). No call may fail with SQLITE_BUSY.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <latch>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "store/job_store.h"
#include "store_test_support.h"

namespace gyrocomp::server::store {
namespace {

constexpr int kBatches = 40;
constexpr int kBatchSize = 10;
constexpr std::int64_t kTotal = kBatches * kBatchSize;

std::string SampleText(const std::string& job_id, std::int64_t index) {
  return job_id + "/" + std::to_string(index);
}

class ConcurrencyTest : public testing::StoreTest {
 protected:
  void Record(const std::exception& error) {
    std::lock_guard lock(errors_mutex_);
    errors_.push_back(error.what());
  }

  // Appends kTotal samples to the job in batches, one transaction each.
  void Write(JobStore& store, const std::string& job_id) {
    try {
      start_.arrive_and_wait();
      for (int batch = 0; batch < kBatches; ++batch) {
        std::vector<Bytes> samples;
        const std::int64_t first = std::int64_t{batch} * kBatchSize;
        for (std::int64_t i = first; i < first + kBatchSize; ++i) {
          samples.push_back(SampleText(job_id, i));
        }
        store.AppendSamples(job_id, first, samples);
      }
    } catch (const std::exception& error) {
      Record(error);
    }
    writers_done_.fetch_add(1);
  }

  // Follows the job's samples as they arrive, checking order and content,
  // until it has all of them (or every writer has stopped).
  void Read(JobStore& store, const std::string& job_id, int writers) {
    try {
      start_.arrive_and_wait();
      std::int64_t next = 0;
      while (next < kTotal) {
        const bool writers_stopped = writers_done_.load() == writers;
        const std::vector<Bytes> samples = store.ReadSamples(job_id, next, 64);
        for (const Bytes& sample : samples) {
          if (sample != SampleText(job_id, next)) {
            throw std::runtime_error("sample " + std::to_string(next) + " reads '" + sample + "'");
          }
          ++next;
        }
        // A committed count is never ahead of the samples it counts.
        if (store.GetJob(job_id)->samples_count < next) throw std::runtime_error("count behind");
        if (samples.empty() && writers_stopped) break;
        ++reads_;
      }
      read_count_ = next;
    } catch (const std::exception& error) {
      Record(error);
    }
  }

  std::latch start_{3};
  std::atomic<int> writers_done_{0};
  std::mutex errors_mutex_;
  std::vector<std::string> errors_;
  std::int64_t read_count_ = -1;
  int reads_ = 0;
};

TEST_F(ConcurrencyTest, TwoWritersAndAReaderEachWithItsOwnStore) {
  std::string job_a, job_b;
  {
    auto setup = Open();
    job_a = StartedJob(*setup).id;
    job_b = StartedJob(*setup).id;
  }
  auto writer_a = Open();
  auto writer_b = Open();
  auto reader = Open();
  std::thread a([&] { Write(*writer_a, job_a); });
  std::thread b([&] { Write(*writer_b, job_b); });
  std::thread r([&] { Read(*reader, job_a, 2); });
  a.join();
  b.join();
  r.join();
  EXPECT_TRUE(errors_.empty()) << errors_.front();
  EXPECT_EQ(read_count_, kTotal);
  EXPECT_EQ(reader->GetJob(job_b)->samples_count, kTotal);
  EXPECT_EQ(reader->ReadSamples(job_b, kTotal - 1, 1).at(0), SampleText(job_b, kTotal - 1));
  RecordProperty("reads", reads_);
}

TEST_F(ConcurrencyTest, OneStoreSharedByThreeThreads) {
  auto store = Open();
  const std::string job_a = StartedJob(*store).id;
  const std::string job_b = StartedJob(*store).id;
  std::thread a([&] { Write(*store, job_a); });
  std::thread b([&] { Write(*store, job_b); });
  std::thread r([&] { Read(*store, job_b, 2); });
  a.join();
  b.join();
  r.join();
  EXPECT_TRUE(errors_.empty()) << errors_.front();
  EXPECT_EQ(read_count_, kTotal);
  EXPECT_EQ(store->GetJob(job_a)->samples_count, kTotal);
}

}  // namespace
}  // namespace gyrocomp::server::store
