// Admission by cost against the real in-process daemon (no workers, so jobs
// stay QUEUED): a sweep is sized from its axes before any point is built,
// and every job is bounded by its estimated simulated time, work and
// result size (daemon/job_cost.h), each refusal RESOURCE_EXHAUSTED naming
// the limit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <string>

#include "../gradation_fixture.h"
#include "daemon/job_cost.h"
#include "daemon/spec_check.h"
#include "daemon_fixture.h"
#include "default_job.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "spec_conversion.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

class AdmissionTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.runner.workers = 0;
  }

  grpc::Status SubmitSweep(const v1::SweepSpec& spec, v1::Sweep* sweep) {
    v1::SubmitSweepRequest request;
    *request.mutable_spec() = spec;
    grpc::ClientContext context;
    return stub_->SubmitSweep(&context, request, sweep);
  }

  grpc::Status SubmitStatus(const v1::JobSpec& spec) {
    grpc::Status status;
    Submit(spec, "", &status);
    return status;
  }
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST_F(AdmissionTest, AHugeSweepIsRefusedFromItsAxesBeforeAnyPointIsBuilt) {
  StartDaemon();
  for (int per_axis : {100, 1000}) {
    SCOPED_TRACE(per_axis);
    v1::SweepSpec spec;
    *spec.mutable_base() = TinySpec();
    for (int i = 0; i < per_axis; ++i) {
      spec.add_pressures_kpa(10 + i);
      spec.add_speeds_rpm(10 + i);
      spec.add_viscosities_cp(i);
    }
    const auto start = std::chrono::steady_clock::now();
    v1::Sweep sweep;
    const grpc::Status status = SubmitSweep(spec, &sweep);
    // Building a million points took 4 s and 690 MB; a billion, bad_alloc.
    EXPECT_LT(SecondsSince(start), 1.0);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
    const std::string points =
        std::to_string(static_cast<long long>(per_axis) * per_axis * per_axis);
    EXPECT_THAT(status.error_message(), HasSubstr("a sweep of " + points + " points"));
    EXPECT_THAT(status.error_message(), HasSubstr("max-queue"));
  }
}

TEST_F(AdmissionTest, MaxDurationCountsEveryStageAndEveryStopCriterion) {
  options_.limits.spec.max_duration_s = 600;
  StartDaemon();
  v1::JobSpec gyrations = TinySpec();
  gyrations.mutable_gyratory()->set_duration(0);
  gyrations.mutable_gyratory()->set_gyrations(1e5);
  gyrations.mutable_gyratory()->set_sample_interval(1);  // core allows a million samples
  grpc::Status status = SubmitStatus(gyrations);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("max-duration-s"));

  // TinySpec with 100 s in one of the preparation stages.
  const auto long_stage = [](const std::string& field) {
    v1::JobSpec spec = TinySpec();
    if (field == "settle_max_time") {
      spec.mutable_gyratory()->set_settle_max_time(100);
    } else {
      spec.mutable_gyratory()->set_tilt_time(100);
    }
    return spec;
  };
  for (const char* field : {"settle_max_time", "tilt_time"}) {
    SCOPED_TRACE(field);
    const v1::JobSpec spec = long_stage(field);
    EXPECT_TRUE(SubmitStatus(spec).ok());  // 100 s of 600
  }
  StopDaemon();
  options_.limits.spec.max_duration_s = 60;
  StartDaemon();
  for (const char* field : {"settle_max_time", "tilt_time"}) {
    SCOPED_TRACE(field);
    const v1::JobSpec spec = long_stage(field);
    status = SubmitStatus(spec);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_THAT(status.error_message(), HasSubstr("max-duration-s"));
    EXPECT_THAT(status.error_message(), HasSubstr("settle_max_time + tilt_time"));
  }
}

TEST_F(AdmissionTest, ATinyTimeStepOrRayleighFractionIsRefusedByItsWork) {
  StartDaemon();
  v1::JobSpec step = TinySpec();
  step.mutable_gyratory()->set_time_step(1e-300);
  v1::JobSpec fraction = TinySpec();
  fraction.mutable_gyratory()->set_rayleigh_fraction(1e-300);
  for (const v1::JobSpec& spec : {step, fraction}) {
    const grpc::Status status = SubmitStatus(spec);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_THAT(status.error_message(), HasSubstr("particle-steps"));
    EXPECT_THAT(status.error_message(), HasSubstr("max-particle-steps"));
  }
  // The same job at its automatic step is admitted.
  EXPECT_TRUE(SubmitStatus(TinySpec()).ok());
}

TEST_F(AdmissionTest, ATargetOnlyJobIsBoundedByTheServersDuration) {
  options_.limits.spec.max_duration_s = 10;
  StartDaemon();
  v1::JobSpec spec = TinySpec();
  spec.mutable_gyratory()->set_duration(0);
  spec.mutable_gyratory()->set_target_solid_fraction(0.99);
  spec.mutable_gyratory()->set_sample_interval(0.01);
  const v1::Job job = Submit(spec);
  // The rest of max-duration-s after settling (0.1 s) and tilting (0.02 s).
  EXPECT_DOUBLE_EQ(job.spec().gyratory().duration(), 10 - 0.1 - 0.02);
  EXPECT_DOUBLE_EQ(job.spec().gyratory().target_solid_fraction(), 0.99);
  StopDaemon();

  // Its work estimate assumes that duration: refused where that is too much.
  options_.limits.spec.max_particle_steps = 1e7;
  StartDaemon();
  const grpc::Status status = SubmitStatus(spec);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("max-particle-steps"));
}

TEST_F(AdmissionTest, AFreeSceneWithTooManyTrajectoryStatesIsRefusedByItsResultSize) {
  StartDaemon();
  v1::JobSpec spec;
  v1::FreeScene* f = spec.mutable_free_scene();
  v1::RandomFill* fill = f->mutable_random_fill();
  fill->set_count(20000);
  fill->set_radius_min(1e-3);
  fill->set_radius_max(1e-3);
  fill->mutable_box_max()->set_x(0.2);
  fill->mutable_box_max()->set_y(0.2);
  fill->mutable_box_max()->set_z(0.2);
  f->set_duration(1e-4);
  for (int id = 0; id < 20000; ++id) f->mutable_output()->add_trajectory_particles(id);
  // 400 samples a particle, 8e6 states: within core's 1e7, beyond the server's rows.
  f->mutable_output()->set_trajectory_interval(2.5e-7);
  const grpc::Status status = SubmitStatus(spec);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("result rows"));
  EXPECT_THAT(status.error_message(), HasSubstr("max-result-rows"));
  // The same scene recording only its first and last states is admitted.
  f->mutable_output()->set_trajectory_interval(0);
  f->mutable_output()->clear_trajectory_particles();
  f->mutable_output()->add_trajectory_particles(0);
  EXPECT_TRUE(SubmitStatus(spec).ok()) << SubmitStatus(spec).error_message();
}

TEST_F(AdmissionTest, SnapshotsCountTowardsTheResultSize) {
  // 150 spheres x 1000 snapshots is 150,000 rows: within the default
  // limit, beyond a server allowing 100,000.
  options_.limits.spec.max_result_rows = 100000;
  StartDaemon();
  v1::JobSpec spec = TinySpec(0.02);
  spec.mutable_gyratory()->set_snapshot_interval(0.02 / 999);
  const grpc::Status status = SubmitStatus(spec);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("a snapshot counts a row per particle"));
  spec.mutable_gyratory()->set_snapshot_interval(0.002);  // 11 of them
  EXPECT_TRUE(SubmitStatus(spec).ok()) << SubmitStatus(spec).error_message();
}

TEST_F(AdmissionTest, ServerInfoReportsEveryLimit) {
  options_.limits.spec.max_particle_steps = 5e11;
  options_.limits.spec.max_result_rows = 12345;
  StartDaemon();
  v1::ServerInfo info;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetServerInfo(&context, v1::GetServerInfoRequest(), &info).ok());
  EXPECT_EQ(info.limits().max_particle_steps(), 5e11);
  EXPECT_EQ(info.limits().max_result_rows(), 12345);
}

TEST(JobCostTest, TheEstimateBoundsARealRunFromAbove) {
  // A real run of the tiny job (its fill is retried taller once): stage IV's
  // step is the one admission assumed, the preparation's no smaller, and
  // so the steps and rows are bounds, not guesses.
  const core::GyratorySpec spec = FromProto(TinySpec(0.004).gyratory());
  const JobCost cost = EstimateGyratoryCost(spec, 600);
  const core::GyratoryResult result = core::RunGyratory(spec);
  ASSERT_FALSE(result.failure) << result.failure->message;
  EXPECT_DOUBLE_EQ(cost.time_step, result.statistics.time_step.time_step);
  EXPECT_LE(cost.preparation_time_step, result.preparation_time_step.time_step);
  EXPECT_GT(cost.preparation_time_step, 0.8 * result.preparation_time_step.time_step);
  EXPECT_EQ(cost.particles, result.particle_count);
  EXPECT_GE(cost.steps, static_cast<double>(result.statistics.steps));
  EXPECT_LT(cost.steps, 1.5 * static_cast<double>(result.statistics.steps));
  EXPECT_GE(cost.result_rows, static_cast<double>(result.samples.size()));
}

TEST(JobCostTest, AGradedFillIsEstimatedFromItsOwnSpheres) {
  // The 12.5 mm blend from 9.5 mm up: the cut, not d (its Sauter mean),
  // binds the step, so an estimate from d would admit too much work.
  v1::JobSpec job = TinySpec(0.004);
  v1::GyratoryScene* g = job.mutable_gyratory();
  g->clear_mean_diameter_mm();
  g->clear_size_spread();
  *g->mutable_gradation() = Blend125(9.5);
  g->set_mold_diameter_mm(80);
  g->set_particle_count(60);
  ASSERT_TRUE(ValidateGyratoryScene(*g).empty());
  const core::GyratorySpec spec = FromProto(*g);
  const JobCost cost = EstimateGyratoryCost(spec, 600);
  const core::GyratoryResult result = core::RunGyratory(spec);
  ASSERT_FALSE(result.failure) << result.failure->message;
  EXPECT_DOUBLE_EQ(cost.time_step, result.statistics.time_step.time_step);
  EXPECT_LE(cost.preparation_time_step, result.preparation_time_step.time_step);
  EXPECT_EQ(cost.particles, result.particle_count);
  EXPECT_GE(cost.steps, static_cast<double>(result.statistics.steps));
}

TEST(JobCostTest, TheDefaultJobFitsTheDefaultLimits) {
  const SpecLimits limits;
  const core::GyratorySpec spec = FromProto(DefaultJobSpec().gyratory());
  const JobCost cost = EstimateGyratoryCost(spec, limits.max_duration_s);
  EXPECT_LE(cost.particles, limits.max_particles);
  EXPECT_LE(cost.simulated_time, limits.max_duration_s);
  EXPECT_LE(cost.particle_steps, limits.max_particle_steps);
  EXPECT_LE(cost.result_rows, static_cast<double>(limits.max_result_rows));
  // docs/daemon.md quotes these.
  std::cout << "default job: " << cost.particles << " particles, " << cost.steps << " steps, "
            << cost.particle_steps << " particle-steps, " << cost.result_rows << " rows\n";
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
