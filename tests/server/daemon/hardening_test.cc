// What an outside probe got around, against the real in-process daemon (no
// workers: jobs stay QUEUED): partial listings, bounded error messages,
// idempotency keys reused for another request, bad enum values, and the
// store's file modes.
#include <gmock/gmock.h>
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <future>
#include <string>

#include "daemon_fixture.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

class HardeningTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.runner.workers = 0;
  }

  grpc::Status List(const v1::ListJobsRequest& request, v1::ListJobsResponse* response) {
    grpc::ClientContext context;
    return stub_->ListJobs(&context, request, response);
  }
};

// A free scene of `count` explicit spheres on a grid: about 75 bytes each.
v1::JobSpec LargeFreeScene(int count) {
  v1::JobSpec spec;
  v1::FreeScene* f = spec.mutable_free_scene();
  for (int i = 0; i < count; ++i) {
    v1::Particle* p = f->add_particles();
    p->set_radius(1e-3);
    p->mutable_position()->set_x(3e-3 * (i % 100));
    p->mutable_position()->set_y(3e-3 * ((i / 100) % 100));
    p->mutable_position()->set_z(3e-3 * (i / 10000) + 1e-2);
    p->mutable_velocity()->set_x(1e-3 * (1 + i % 7));
    p->mutable_velocity()->set_y(1e-3 * (1 + i % 5));
  }
  f->set_duration(1e-4);
  return spec;
}

TEST_F(HardeningTest, ListJobsLeavesTheSpecsBulkOutUnlessAskedAndBoundsAPage) {
  StartDaemon();
  const v1::JobSpec large = LargeFreeScene(20000);  // ~1.5 MB
  // Two fit in a page's 3 MiB, three do not.
  ASSERT_GT(large.ByteSizeLong(), (3u << 20) / 3);
  ASSERT_LE(large.ByteSizeLong(), (3u << 20) / 2);
  for (int i = 0; i < 4; ++i) Submit(large);

  // BASIC (the default) leaves the particles out. The page budget counts
  // the specs read from the store, whatever the view, so that memory stays
  // bounded too: two to a page here.
  v1::ListJobsRequest request;
  v1::ListJobsResponse basic;
  ASSERT_TRUE(List(request, &basic).ok());
  ASSERT_EQ(basic.jobs_size(), 2);
  EXPECT_LT(basic.ByteSizeLong(), 5000u);
  v1::ListJobsRequest next = request;
  next.set_page_token(basic.next_page_token());
  v1::ListJobsResponse rest;
  ASSERT_TRUE(List(next, &rest).ok());
  EXPECT_EQ(rest.jobs_size(), 2);
  EXPECT_TRUE(rest.next_page_token().empty());
  basic.MergeFrom(rest);
  for (const v1::Job& job : basic.jobs()) {
    EXPECT_EQ(job.spec().free_scene().particles_size(), 0);
    EXPECT_EQ(job.spec().free_scene().duration(), 1e-4);  // the scalars stay
    EXPECT_EQ(job.particle_count(), 20000);
  }

  // FULL has the specs, and a page stops before its specs pass 3 MiB.
  request.set_view(v1::JOB_VIEW_FULL);
  v1::ListJobsResponse full;
  ASSERT_TRUE(List(request, &full).ok());
  EXPECT_EQ(full.jobs_size(), 2);
  EXPECT_FALSE(full.next_page_token().empty());
  EXPECT_EQ(full.jobs(0).spec().free_scene().particles_size(), 20000);
  request.set_page_token(full.next_page_token());
  ASSERT_TRUE(List(request, &full).ok());
  EXPECT_EQ(full.jobs_size(), 2);
  EXPECT_TRUE(full.next_page_token().empty());

  // GetJob keeps the whole job.
  v1::Job job;
  ASSERT_TRUE(GetJob(basic.jobs(0).id(), &job).ok());
  EXPECT_EQ(job.spec().free_scene().particles_size(), 20000);
}

TEST_F(HardeningTest, AnUnknownStateOrViewIsInvalidArgument) {
  StartDaemon();
  Submit(TinySpec());
  v1::ListJobsRequest request;
  request.set_state(static_cast<v1::Job::State>(99));
  v1::ListJobsResponse response;
  grpc::Status status = List(request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("state"));
  EXPECT_THAT(status.error_message(), HasSubstr("99"));
  request.set_state(v1::Job::STATE_UNSPECIFIED);
  request.set_view(static_cast<v1::JobView>(7));
  status = List(request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("view"));
}

TEST_F(HardeningTest, ALongIdIsNotFoundWithTheIdCutShort) {
  StartDaemon();
  const std::string id(10000, 'x');
  v1::Job job;
  grpc::Status status = GetJob(id, &job);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND) << status.error_message();
  EXPECT_LT(status.error_message().size(), 200u);
  EXPECT_THAT(status.error_message(), HasSubstr("(10000 characters)"));
  {
    v1::CancelJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    EXPECT_EQ(stub_->CancelJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::DeleteJobRequest request;
    request.set_job_id(id);
    google::protobuf::Empty empty;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->DeleteJob(&context, request, &empty).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::GetResultRequest request;
    request.set_job_id(id);
    v1::JobResult result;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->GetResult(&context, request, &result).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::GetSweepRequest request;
    request.set_sweep_id(id);
    v1::Sweep sweep;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->GetSweep(&context, request, &sweep).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::WatchJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    auto reader = stub_->WatchJob(&context, request);
    v1::JobEvent event;
    while (reader->Read(&event)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  // A long request_id is refused by name, also cut short.
  grpc::Status submitted;
  Submit(TinySpec(), std::string(5000, 'r'), &submitted);
  EXPECT_EQ(submitted.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(submitted.error_message(), HasSubstr("request_id"));
  EXPECT_LT(submitted.error_message().size(), 400u);
}

TEST_F(HardeningTest, ASweepOfAThousandInvalidPointsIsInvalidArgumentWithABoundedMessage) {
  StartDaemon();
  v1::SubmitSweepRequest request;
  *request.mutable_spec()->mutable_base() = TinySpec();
  for (int i = 0; i < 1000; ++i) request.mutable_spec()->add_pressures_kpa(-1 - i);
  v1::Sweep sweep;
  grpc::ClientContext context;
  const grpc::Status status = stub_->SubmitSweep(&context, request, &sweep);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("1000 violations"));
  EXPECT_THAT(status.error_message(), HasSubstr("points[0].gyratory.pressure_kpa"));
  EXPECT_THAT(status.error_message(), HasSubstr("... and 980 more"));
  EXPECT_LE(status.error_message().size(), 2100u);
}

TEST_F(HardeningTest, ARequestIdReusedForADifferentRequestIsAlreadyExists) {
  StartDaemon();
  v1::JobSpec first = TinySpec();
  first.mutable_gyratory()->set_pressure_kpa(10);
  v1::JobSpec other = TinySpec();
  other.mutable_gyratory()->set_pressure_kpa(50);
  const v1::Job job = Submit(first, "R1");
  grpc::Status status;
  Submit(other, "R1", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_THAT(status.error_message(), HasSubstr("request_id 'R1'"));
  EXPECT_THAT(status.error_message(), HasSubstr(job.id()));
  EXPECT_THAT(status.error_message(), HasSubstr("different spec"));
  // Another priority is another request too; the same request is the same job.
  {
    v1::SubmitJobRequest request;
    *request.mutable_spec() = first;
    request.set_request_id("R1");
    request.set_priority(5);
    v1::Job answer;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->SubmitJob(&context, request, &answer).error_code(),
              grpc::StatusCode::ALREADY_EXISTS);
  }
  EXPECT_EQ(Submit(first, "R1").id(), job.id());

  v1::SubmitSweepRequest sweep_request;
  *sweep_request.mutable_spec()->mutable_base() = TinySpec();
  sweep_request.mutable_spec()->add_pressures_kpa(10);
  sweep_request.set_request_id("S1");
  v1::Sweep sweep;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->SubmitSweep(&context, sweep_request, &sweep).ok());
  }
  sweep_request.mutable_spec()->add_pressures_kpa(20);
  {
    grpc::ClientContext context;
    v1::Sweep again;
    status = stub_->SubmitSweep(&context, sweep_request, &again);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::ALREADY_EXISTS);
    EXPECT_THAT(status.error_message(), HasSubstr("request_id 'S1'"));
  }
}

TEST_F(HardeningTest, TheStoreIsReadableByItsOwnerOnly) {
  StartDaemon();
  Submit(TinySpec());  // so the -wal file exists
  struct stat info {};
  for (const char* suffix : {"", "-wal", "-shm"}) {
    SCOPED_TRACE(suffix);
    ASSERT_EQ(::stat((options_.database_path + suffix).c_str(), &info), 0);
    EXPECT_EQ(info.st_mode & 0777, 0600u);
  }
  ASSERT_EQ(::stat(dir_.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0700u);
}

TEST_F(HardeningTest, ASecondDaemonOnTheSameStoreIsRefused) {
  StartDaemon();
  DaemonOptions second = options_;
  second.listen = "127.0.0.1:0";
  Daemon other(second);
  try {
    other.Start();
    ADD_FAILURE() << "a second daemon started on the same store";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("in use by another gyrocompd"));
  }
  // The first one is unharmed.
  EXPECT_FALSE(Submit(TinySpec()).id().empty());
}

TEST_F(HardeningTest, AnUndecodableRequestIsInvalidArgumentAndAnUnknownMethodUnimplemented) {
  StartDaemon();
  grpc::GenericStub generic(channel_);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  // Field 1 (job_id) as a string whose length runs past the end.
  const std::string garbage("\x0a\xff\xff\xff\x0f", 5);
  grpc::Slice slice(garbage);
  grpc::ByteBuffer request(&slice, 1);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  generic.UnaryCall(&context, "/gyrocomp.v1.CompactionService/GetJob", grpc::StubOptions(),
                    &request, &response, [&](grpc::Status s) { done.set_value(s); });
  const grpc::Status status = done.get_future().get();
  // gRPC itself says UNIMPLEMENTED with no message here; the daemon rewrites it.
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(),
              HasSubstr("could not be decoded as a gyrocomp.v1.GetJobRequest"));

  // A method the service does not have stays UNIMPLEMENTED.
  grpc::ClientContext unknown_context;
  unknown_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  std::promise<grpc::Status> unknown_done;
  generic.UnaryCall(&unknown_context, "/gyrocomp.v1.CompactionService/NoSuchMethod",
                    grpc::StubOptions(), &request, &response,
                    [&](grpc::Status s) { unknown_done.set_value(s); });
  EXPECT_EQ(unknown_done.get_future().get().error_code(), grpc::StatusCode::UNIMPLEMENTED);
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
