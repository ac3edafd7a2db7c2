// The partial result of a running job, on a real store without a server:
// stage reports accumulate (a rerun replaces them), gyration rows come from
// the first sample at or past each completed gyration.
#include "daemon/partial_result.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace gyrocomp::server::daemon {
namespace {

class PartialResultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() /
            ("gyrocompd_partial_" + std::to_string(::getpid()) + ".sqlite");
    std::filesystem::remove(path_);
    store_ = std::make_unique<store::JobStore>(path_.string());
    job_ = store_->CreateJob("", "spec").job;
    job_ = store_->TransitionJob(job_.id, store::JobState::kQueued, store::JobState::kRunning);
  }
  void TearDown() override {
    store_.reset();
    for (const char* suffix : {"", "-wal", "-shm"})
      std::filesystem::remove(path_.string() + suffix);
  }

  static core::StageReport Stage(const std::string& name) {
    core::StageReport stage;
    stage.name = name;
    stage.solid_fraction = 0.5;
    return stage;
  }

  std::vector<std::string> StageNames() {
    v1::JobResult result;
    result.ParseFromString(*store_->GetResult(job_.id));
    EXPECT_TRUE(IsPartial(result));
    std::vector<std::string> names;
    for (const v1::StageReport& stage : result.gyratory().stages()) names.push_back(stage.name());
    return names;
  }

  std::filesystem::path path_;
  std::unique_ptr<store::JobStore> store_;
  store::Job job_;
};

TEST_F(PartialResultTest, StagesAccumulateAndARerunStartsThemOver) {
  RecordStage(*store_, job_.id, Stage("fill"));
  RecordStage(*store_, job_.id, Stage("settle"));
  EXPECT_EQ(StageNames(), (std::vector<std::string>{"fill", "settle"}));
  RecordStage(*store_, job_.id, Stage("fill"));  // stages I-III ran again after a restart
  EXPECT_EQ(StageNames(), std::vector<std::string>{"fill"});
}

TEST_F(PartialResultTest, GyrationRowsComeFromTheFirstSampleAtOrPastEachGyration) {
  // 0.3 gyrations per sample: gyration 1 lands on sample 4 (1.2), 2 on sample 7 (2.1).
  std::vector<store::Bytes> samples;
  for (int i = 0; i < 8; ++i) {
    v1::CompactionSample sample;
    sample.set_t(0.1 * i);
    sample.set_gyrations(0.3 * i);
    sample.set_solid_fraction(0.5 + 0.01 * i);
    samples.push_back(sample.SerializeAsString());
  }
  store_->AppendSamples(job_.id, 0, samples);
  job_ = *store_->GetJob(job_.id);

  v1::GyratoryResult partial;
  CompletePartial(*store_, job_, &partial);
  EXPECT_EQ(partial.samples_size(), 8);
  ASSERT_EQ(partial.gyrations_size(), 3);
  EXPECT_EQ(partial.gyrations(1).gyration(), 1);
  EXPECT_DOUBLE_EQ(partial.gyrations(1).t(), 0.4);
  EXPECT_DOUBLE_EQ(partial.gyrations(2).solid_fraction(), 0.57);
  EXPECT_NEAR(partial.gyrations(2).air_voids_percent(), 43.0, 1e-9);
}

TEST_F(PartialResultTest, AFinalResultIsNotPartial) {
  v1::JobResult result;
  result.mutable_gyratory()->set_status(v1::GyratoryResult::SUCCEEDED);
  EXPECT_FALSE(IsPartial(result));
  result.mutable_free_scene();
  EXPECT_FALSE(IsPartial(result));
}

}  // namespace
}  // namespace gyrocomp::server::daemon
