// The unary calls of CompactionService against the real in-process daemon.
#include <gmock/gmock.h>
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.h"
#include "gyrocomp/core/gyratory_scene.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

class ServiceTest : public DaemonTest {
 protected:
  // Cancels a running job, expects CANCELLED within a second, returns its result.
  v1::JobResult CancelWithinASecond(const std::string& id) {
    v1::CancelJobRequest cancel;
    cancel.set_job_id(id);
    v1::Job acknowledged;
    const auto start = std::chrono::steady_clock::now();
    {
      grpc::ClientContext context;
      EXPECT_TRUE(stub_->CancelJob(&context, cancel, &acknowledged).ok());
    }
    const v1::Job done = WaitFor(id, Finished, 5);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(done.state(), v1::Job::CANCELLED);
    EXPECT_LT(seconds, 1.0);
    v1::GetResultRequest request;
    request.set_job_id(id);
    v1::JobResult result;
    grpc::ClientContext context;
    EXPECT_TRUE(stub_->GetResult(&context, request, &result).ok());
    return result;
  }
};

// No workers: jobs stay QUEUED, so queue-only behaviour is deterministic.
class QueueOnlyTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.runner.workers = 0;
  }
};

TEST_F(ServiceTest, SubmittedJobRunsToSucceededAndGetResultReturnsItsSamples) {
  StartDaemon();
  const v1::Job submitted = Submit(TinySpec());
  EXPECT_FALSE(submitted.id().empty());
  EXPECT_EQ(submitted.state(), v1::Job::QUEUED);
  EXPECT_TRUE(submitted.has_create_time());

  const v1::Job done = WaitFor(submitted.id(), Finished);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason();
  EXPECT_TRUE(done.has_start_time());
  EXPECT_TRUE(done.has_finish_time());
  EXPECT_DOUBLE_EQ(done.progress().fraction_done(), 1.0);
  EXPECT_GE(done.progress().samples(), 10);
  EXPECT_NEAR(done.progress().last_sample_t(), 0.02, 1e-3);

  v1::GetResultRequest request;
  request.set_job_id(submitted.id());
  v1::JobResult result;
  grpc::ClientContext context;
  const grpc::Status status = stub_->GetResult(&context, request, &result);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_TRUE(result.has_gyratory());
  EXPECT_EQ(result.gyratory().status(), v1::GyratoryResult::SUCCEEDED);
  EXPECT_EQ(result.gyratory().samples_size(), done.progress().samples());
  EXPECT_EQ(result.gyratory().stop_reason(), "duration");
}

// Every job carries its effective spec: what it sets as written, the rest
// at core's defaults in the spec's units, so that clients restate none.
TEST_F(QueueOnlyTest, AJobCarriesItsSpecWithEveryDefaultFilledIn) {
  StartDaemon();
  const v1::JobSpec spec = TinySpec();
  const v1::Job submitted = Submit(spec);
  const core::GyratorySpec defaults;
  v1::ListJobsResponse listed;  // the BASIC view
  {
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->ListJobs(&context, v1::ListJobsRequest(), &listed).ok());
    ASSERT_EQ(listed.jobs_size(), 1);
  }
  for (const v1::Job& job : {submitted, WaitFor(submitted.id(), [](const v1::Job&) { return true; }),
                             listed.jobs(0)}) {
    ASSERT_TRUE(job.effective_spec().has_gyratory());
    const v1::GyratoryScene& g = job.effective_spec().gyratory();
    // As written.
    EXPECT_EQ(g.pressure_kpa(), spec.gyratory().pressure_kpa());
    EXPECT_EQ(g.mold_diameter_mm(), spec.gyratory().mold_diameter_mm());
    EXPECT_EQ(g.load_time(), spec.gyratory().load_time());
    // Core's defaults, converted.
    ASSERT_TRUE(g.has_tilt_deg());
    EXPECT_DOUBLE_EQ(g.tilt_deg() * core::kDegree, defaults.tilt);
    ASSERT_TRUE(g.has_size_spread());
    EXPECT_EQ(g.size_spread(), defaults.size_spread);
    EXPECT_EQ(g.threads(), defaults.threads);
    EXPECT_EQ(g.core_margin_d(), core::kDefaultCoreMarginD);
    EXPECT_EQ(g.lubrication_cutoff_min_d(), core::kDefaultLubricationCutoffMinD);
    EXPECT_EQ(g.material().youngs_modulus(), defaults.material.youngs_modulus);
    EXPECT_EQ(g.wall_friction(), defaults.material.friction);
    // The spec itself is as submitted.
    EXPECT_FALSE(job.spec().gyratory().has_tilt_deg());
  }
}

TEST_F(QueueOnlyTest, TheStandardHealthServiceAnswersServing) {
  StartDaemon();
  // grpc.health.v1.Health/Check by hand, without its generated stubs: an
  // empty HealthCheckRequest (the whole server) is zero bytes, and
  // HealthCheckResponse{status: SERVING (1)} is field 1 = 1, bytes 08 01.
  grpc::GenericStub generic(channel_);
  grpc::ClientContext context;
  const grpc::Slice empty(std::string{});
  grpc::ByteBuffer request(&empty, 1);  // a default ByteBuffer is no message at all
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                    &response, [&](grpc::Status status) { done.set_value(status); });
  const grpc::Status status = done.get_future().get();
  ASSERT_TRUE(status.ok()) << status.error_message();
  std::vector<grpc::Slice> slices;
  ASSERT_TRUE(response.Dump(&slices).ok());
  std::string bytes;
  for (const grpc::Slice& slice : slices) {
    bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  }
  EXPECT_EQ(bytes, std::string("\x08\x01", 2));
}

TEST_F(QueueOnlyTest, ResubmitWithTheSameRequestIdReturnsTheSameJob) {
  StartDaemon();
  const v1::Job first = Submit(TinySpec(), "request-1");
  const v1::Job again = Submit(TinySpec(), "request-1");
  const v1::Job other = Submit(TinySpec(), "request-2");
  EXPECT_EQ(first.id(), again.id());
  EXPECT_NE(first.id(), other.id());
  EXPECT_EQ(again.request_id(), "request-1");
}

TEST_F(QueueOnlyTest, GetServerInfoReportsVersionLimitsAndJobCounts) {
  options_.limits.spec.max_particles = 1234;
  options_.limits.max_queue = 7;
  StartDaemon();
  Submit(TinySpec());
  Submit(TinySpec());
  v1::ServerInfo info;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetServerInfo(&context, v1::GetServerInfoRequest(), &info).ok());
  EXPECT_FALSE(info.version().empty());
  EXPECT_EQ(info.workers(), 0);
  EXPECT_EQ(info.limits().max_particles(), 1234);
  EXPECT_EQ(info.limits().max_queue(), 7);
  EXPECT_EQ(info.limits().max_request_bytes(), options_.max_request_bytes);
  EXPECT_EQ(info.job_counts().queued(), 2);
  EXPECT_EQ(info.job_counts().succeeded(), 0);
  EXPECT_GT(info.start_time().seconds(), 1600000000);
}

TEST_F(QueueOnlyTest, InvalidSpecIsInvalidArgumentNamingEveryBadField) {
  StartDaemon();
  v1::JobSpec spec = TinySpec();
  spec.mutable_gyratory()->set_pressure_kpa(-1);
  spec.mutable_gyratory()->set_speed_rpm(-5);
  spec.mutable_gyratory()->set_size_spread(2);
  grpc::Status status;
  Submit(spec, "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("gyratory.pressure_kpa"));
  EXPECT_THAT(status.error_message(), HasSubstr("gyratory.speed_rpm"));
  EXPECT_THAT(status.error_message(), HasSubstr("gyratory.size_spread"));
  EXPECT_THAT(status.error_message(), HasSubstr("allowed"));

  Submit(v1::JobSpec(), "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("spec.scene"));
}

TEST_F(QueueOnlyTest, LimitsAreResourceExhausted) {
  options_.limits.spec.max_particles = 100;
  options_.limits.max_queue = 2;
  StartDaemon();
  grpc::Status status;
  Submit(TinySpec(), "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("150 particles"));

  v1::JobSpec small = TinySpec();
  small.mutable_gyratory()->set_particle_count(80);
  Submit(small);
  Submit(small);
  Submit(small, "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("queue is full"));
  EXPECT_THAT(status.error_message(), HasSubstr("2 jobs queued"));
}

TEST_F(QueueOnlyTest, ARetriedSubmitSucceedsEvenWhenTheQueueIsFull) {
  options_.limits.max_queue = 2;
  StartDaemon();
  const v1::Job first = Submit(TinySpec(), "request-1");
  Submit(TinySpec(), "request-2");
  grpc::Status status;
  Submit(TinySpec(), "request-3", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const v1::Job again = Submit(TinySpec(), "request-1", &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(again.id(), first.id());
}

TEST_F(QueueOnlyTest, ARetriedSweepSucceedsEvenWhenTheQueueIsFull) {
  options_.limits.max_queue = 2;
  StartDaemon();
  v1::SubmitSweepRequest request;
  *request.mutable_spec()->mutable_base() = TinySpec();
  request.mutable_spec()->add_pressures_kpa(10);
  request.mutable_spec()->add_pressures_kpa(20);
  request.set_request_id("sweep-1");
  v1::Sweep first;
  v1::Sweep again;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->SubmitSweep(&context, request, &first).ok());
  }
  {
    grpc::ClientContext context;
    const grpc::Status status = stub_->SubmitSweep(&context, request, &again);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  EXPECT_EQ(again.id(), first.id());
  grpc::Status status;
  Submit(TinySpec(), "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

TEST_F(QueueOnlyTest, TheQueueLimitCountsExactlyBeyondAListingPage) {
  // More than a listing's default page (50), so a count by paging would stop short.
  options_.limits.max_queue = 60;
  StartDaemon();
  for (int i = 0; i < 60; ++i) Submit(TinySpec());
  grpc::Status status;
  Submit(TinySpec(), "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("60 jobs queued"));
}

TEST_F(QueueOnlyTest, ARequestOverMaxRequestBytesIsResourceExhausted) {
  options_.max_request_bytes = 4096;
  StartDaemon();
  grpc::Status status;
  Submit(TinySpec(), std::string(8192, 'x'), &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  Submit(TinySpec(), "small", &status);
  EXPECT_TRUE(status.ok()) << status.error_message();
}

TEST_F(QueueOnlyTest, UnknownIdIsNotFound) {
  StartDaemon();
  v1::Job job;
  EXPECT_EQ(GetJob("no-such-job", &job).error_code(), grpc::StatusCode::NOT_FOUND);
  {
    v1::CancelJobRequest request;
    request.set_job_id("no-such-job");
    grpc::ClientContext context;
    EXPECT_EQ(stub_->CancelJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::GetResultRequest request;
    request.set_job_id("no-such-job");
    v1::JobResult result;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->GetResult(&context, request, &result).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::WatchJobRequest request;
    request.set_job_id("no-such-job");
    grpc::ClientContext context;
    auto reader = stub_->WatchJob(&context, request);
    v1::JobEvent event;
    EXPECT_FALSE(reader->Read(&event));
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  EXPECT_EQ(GetJob("", &job).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(QueueOnlyTest, QueuedJobHasNoResultAndCannotBeDeletedButCancelsAtOnce) {
  StartDaemon();
  const v1::Job job = Submit(TinySpec());
  {
    v1::GetResultRequest request;
    request.set_job_id(job.id());
    v1::JobResult result;
    grpc::ClientContext context;
    const grpc::Status status = stub_->GetResult(&context, request, &result);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_THAT(status.error_message(), HasSubstr("QUEUED"));
  }
  v1::DeleteJobRequest remove;
  remove.set_job_id(job.id());
  google::protobuf::Empty empty;
  {
    grpc::ClientContext context;
    EXPECT_EQ(stub_->DeleteJob(&context, remove, &empty).error_code(),
              grpc::StatusCode::FAILED_PRECONDITION);
  }
  v1::CancelJobRequest cancel;
  cancel.set_job_id(job.id());
  v1::Job cancelled;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->CancelJob(&context, cancel, &cancelled).ok());
  }
  EXPECT_EQ(cancelled.state(), v1::Job::CANCELLED);
  {
    grpc::ClientContext context;
    EXPECT_TRUE(stub_->DeleteJob(&context, remove, &empty).ok());
  }
  v1::Job gone;
  EXPECT_EQ(GetJob(job.id(), &gone).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(QueueOnlyTest, ListJobsPagesThroughEveryJobOnceAndFiltersByState) {
  StartDaemon();
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(Submit(TinySpec()).id());
  {
    v1::CancelJobRequest cancel;
    cancel.set_job_id(ids[1]);
    v1::Job job;
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->CancelJob(&context, cancel, &job).ok());
  }
  std::vector<std::string> listed;
  std::string token;
  int pages = 0;
  do {
    v1::ListJobsRequest request;
    request.set_page_size(2);
    request.set_page_token(token);
    v1::ListJobsResponse response;
    grpc::ClientContext context;
    const grpc::Status status = stub_->ListJobs(&context, request, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_LE(response.jobs_size(), 2);
    for (const v1::Job& job : response.jobs()) listed.push_back(job.id());
    token = response.next_page_token();
    ++pages;
  } while (!token.empty() && pages < 10);
  EXPECT_EQ(pages, 3);
  // Every job exactly once. (Not compared in submit order: the store orders
  // by created_ms, then by the random id, so jobs created within one
  // millisecond list in id order.)
  EXPECT_THAT(listed, ::testing::UnorderedElementsAreArray(ids));

  v1::ListJobsRequest request;
  request.set_state(v1::Job::CANCELLED);
  v1::ListJobsResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->ListJobs(&context, request, &response).ok());
  ASSERT_EQ(response.jobs_size(), 1);
  EXPECT_EQ(response.jobs(0).id(), ids[1]);

  v1::ListJobsRequest bad;
  bad.set_page_token("not-a-token");
  grpc::ClientContext bad_context;
  EXPECT_EQ(stub_->ListJobs(&bad_context, bad, &response).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ServiceTest, GetResultOfARunningJobHasTheSamplesGyrationsAndStagesSoFar) {
  StartDaemon();
  const v1::Job submitted = Submit(TinySpec(/*duration=*/5.0));
  const v1::Job running = WaitFor(submitted.id(), [](const v1::Job& job) {
    return Finished(job) || job.progress().samples() >= 5;
  });
  ASSERT_EQ(running.state(), v1::Job::RUNNING);

  v1::GetResultRequest request;
  request.set_job_id(submitted.id());
  v1::JobResult result;
  {
    grpc::ClientContext context;
    const grpc::Status status = stub_->GetResult(&context, request, &result);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  ASSERT_TRUE(result.has_gyratory());
  const v1::GyratoryResult& partial = result.gyratory();
  EXPECT_EQ(partial.status(), v1::GyratoryResult::STATUS_UNSPECIFIED);
  EXPECT_GE(partial.samples_size(), 5);
  // Stages I-III are done, stage IV is not.
  ASSERT_EQ(partial.stages_size(), 3);
  EXPECT_EQ(partial.stages(0).name(), "fill");
  EXPECT_EQ(partial.stages(2).name(), "tilt");
  // Gyration 0 is the start of loading: the first sample.
  ASSERT_GE(partial.gyrations_size(), 1);
  EXPECT_EQ(partial.gyrations(0).gyration(), 0);
  EXPECT_DOUBLE_EQ(partial.gyrations(0).t(), 0.0);
  EXPECT_DOUBLE_EQ(partial.gyrations(0).solid_fraction(), partial.samples(0).solid_fraction());

  v1::CancelJobRequest cancel;
  cancel.set_job_id(submitted.id());
  v1::Job cancelled;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelJob(&context, cancel, &cancelled).ok());
  EXPECT_EQ(WaitFor(submitted.id(), Finished).state(), v1::Job::CANCELLED);
}

TEST_F(ServiceTest, CancellingARunningJobTakesEffectWithinASecond) {
  StartDaemon();
  const v1::Job job = Submit(TinySpec(/*duration=*/5.0));
  // In stage IV (it has samples), where a run spends nearly all its time.
  WaitFor(job.id(), [](const v1::Job& j) { return j.progress().samples() > 0; });

  // Running and not finished: deleting it is refused.
  v1::DeleteJobRequest remove;
  remove.set_job_id(job.id());
  google::protobuf::Empty empty;
  {
    grpc::ClientContext context;
    EXPECT_EQ(stub_->DeleteJob(&context, remove, &empty).error_code(),
              grpc::StatusCode::FAILED_PRECONDITION);
  }
  const v1::JobResult result = CancelWithinASecond(job.id());
  EXPECT_EQ(result.gyratory().status(), v1::GyratoryResult::CANCELLED);
}

TEST_F(ServiceTest, AJobThatTripsAGuardEndsFailedWithTheGuardsReason) {
  StartDaemon();
  v1::JobSpec spec = TinySpec();
  spec.mutable_gyratory()->mutable_guards()->set_kinetic_energy_limit(1e-12);
  const v1::Job done = WaitFor(Submit(spec).id(), Finished);
  EXPECT_EQ(done.state(), v1::Job::FAILED);
  EXPECT_THAT(done.failure_reason(), HasSubstr("kinetic_energy"));

  v1::GetResultRequest request;
  request.set_job_id(done.id());
  v1::JobResult result;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetResult(&context, request, &result).ok());
  EXPECT_EQ(result.gyratory().status(), v1::GyratoryResult::FAILED);
  EXPECT_EQ(result.gyratory().failure().guard(), "kinetic_energy");
}

TEST_F(ServiceTest, SweepQueuesOneJobPerPoint) {
  options_.runner.workers = 0;
  StartDaemon();
  v1::SubmitSweepRequest request;
  *request.mutable_spec()->mutable_base() = TinySpec();
  request.mutable_spec()->add_pressures_kpa(10);
  request.mutable_spec()->add_pressures_kpa(20);
  request.mutable_spec()->add_speeds_rpm(30);
  request.mutable_spec()->add_speeds_rpm(100);
  request.mutable_spec()->add_speeds_rpm(-1);  // invalid: named by its point
  v1::Sweep sweep;
  {
    grpc::ClientContext context;
    const grpc::Status status = stub_->SubmitSweep(&context, request, &sweep);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr("points[2].gyratory.speed_rpm"));
    EXPECT_THAT(status.error_message(), HasSubstr("points[5].gyratory.speed_rpm"));
  }
  request.mutable_spec()->mutable_speeds_rpm()->RemoveLast();
  request.set_request_id("sweep-1");
  {
    grpc::ClientContext context;
    const grpc::Status status = stub_->SubmitSweep(&context, request, &sweep);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  ASSERT_EQ(sweep.job_ids_size(), 4);
  EXPECT_EQ(sweep.counts().queued(), 4);
  v1::Job point;
  ASSERT_TRUE(GetJob(sweep.job_ids(1), &point).ok());
  EXPECT_EQ(point.sweep_id(), sweep.id());
  EXPECT_DOUBLE_EQ(point.spec().gyratory().pressure_kpa(), 10);
  EXPECT_DOUBLE_EQ(point.spec().gyratory().speed_rpm(), 100);

  v1::CancelSweepRequest cancel;
  cancel.set_sweep_id(sweep.id());
  v1::Sweep cancelled;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelSweep(&context, cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.counts().cancelled(), 4);
  EXPECT_TRUE(cancelled.done());
}

// Seeds are the innermost axis: each point repeated on packings of its own.
TEST_F(ServiceTest, ASweepOverSeedsRepeatsEachPointWithEachSeed) {
  options_.runner.workers = 0;
  StartDaemon();
  v1::SubmitSweepRequest request;
  *request.mutable_spec()->mutable_base() = TinySpec();
  request.mutable_spec()->add_pressures_kpa(10);
  request.mutable_spec()->add_pressures_kpa(20);
  for (std::uint64_t seed : {7u, 8u, 9u}) request.mutable_spec()->add_seeds(seed);
  request.set_request_id("sweep-seeds");
  v1::Sweep sweep;
  grpc::ClientContext context;
  const grpc::Status status = stub_->SubmitSweep(&context, request, &sweep);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(sweep.job_ids_size(), 6);
  EXPECT_EQ(sweep.spec().seeds_size(), 3);
  const std::vector<std::pair<double, std::uint64_t>> expected = {
      {10, 7}, {10, 8}, {10, 9}, {20, 7}, {20, 8}, {20, 9}};
  for (int k = 0; k < 6; ++k) {
    v1::Job point;
    ASSERT_TRUE(GetJob(sweep.job_ids(k), &point).ok());
    EXPECT_DOUBLE_EQ(point.spec().gyratory().pressure_kpa(), expected[static_cast<std::size_t>(k)].first);
    EXPECT_EQ(point.spec().gyratory().seed(), expected[static_cast<std::size_t>(k)].second) << k;
  }
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing

namespace gyrocomp::server::daemon::testing {
namespace {

// A free scene long enough to be cancelled while it runs: a soft bed of
// spheres settling in a box for ten simulated seconds.
v1::JobSpec LongFreeScene() {
  v1::JobSpec spec;
  v1::FreeScene* f = spec.mutable_free_scene();
  v1::Material* m = f->add_materials();
  m->set_youngs_modulus(1e8);
  v1::RandomFill* fill = f->mutable_random_fill();
  fill->set_count(60);
  fill->set_radius_min(0.8e-3);
  fill->set_radius_max(1.2e-3);
  fill->mutable_box_max()->set_x(0.01);
  fill->mutable_box_max()->set_y(0.01);
  fill->mutable_box_max()->set_z(0.02);
  v1::Plane* floor = f->add_planes();
  floor->mutable_normal()->set_z(1.0);
  f->mutable_gravity()->set_z(-9.81);
  f->set_duration(10.0);
  return spec;
}

TEST_F(ServiceTest, CancellingARunningFreeSceneTakesEffectWithinASecond) {
  StartDaemon();
  const v1::Job job = Submit(LongFreeScene());
  WaitFor(job.id(), [](const v1::Job& j) { return j.state() == v1::Job::RUNNING; });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const v1::JobResult result = CancelWithinASecond(job.id());
  EXPECT_EQ(result.free_scene().status(), v1::FreeSceneResult::CANCELLED);
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
