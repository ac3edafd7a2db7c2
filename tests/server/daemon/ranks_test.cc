// JobSpec.ranks without MPI: its validation (the field and the allowed range
// named, the server's max-ranks-per-job), the effective spec and server info
// stating it, and the lease protocol giving a worker only jobs of its ranks
// (the real daemon in-process, a real worker port on loopback and the
// worker's own client code). mpi_ranks_test.cc runs such jobs with mpirun.
#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <string>
#include <thread>

#include "daemon/slurm_commands.h"
#include "daemon_fixture.h"
#include "lease_client.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

class RanksTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.limits.spec.max_ranks_per_job = 3;
  }

  v1::ServerInfo Info() {
    v1::ServerInfo info;
    grpc::ClientContext context;
    EXPECT_TRUE(stub_->GetServerInfo(&context, v1::GetServerInfoRequest(), &info).ok());
    return info;
  }
};

TEST_F(RanksTest, RanksOutsideOneToTheServersMaximumAreRefusedNamingTheFieldAndTheRange) {
  options_.runner.workers = 0;
  StartDaemon();
  EXPECT_EQ(Info().limits().max_ranks_per_job(), 3);
  v1::JobSpec spec = TinySpec();
  grpc::Status status;

  spec.set_ranks(0);
  Submit(spec, "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("ranks"));
  EXPECT_THAT(status.error_message(), HasSubstr("1 to 3 (this server's max-ranks-per-job)"));

  spec.set_ranks(4);
  Submit(spec, "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(),
              HasSubstr("ranks: 4 MPI ranks exceed this server's limit of 3"));
  EXPECT_THAT(status.error_message(), HasSubstr("max-ranks-per-job; allowed: 1 to 3"));

  // A bad rank count is listed with the scene's own violations.
  spec.set_ranks(-1);
  spec.mutable_gyratory()->set_pressure_kpa(-5);
  Submit(spec, "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("2 violations"));
  EXPECT_THAT(status.error_message(), HasSubstr("pressure_kpa"));
  EXPECT_THAT(status.error_message(), HasSubstr("ranks"));

  // A free scene takes the same range (the engine splits it over ranks too).
  v1::JobSpec free;
  free.mutable_free_scene()->set_duration(1e-4);
  v1::Particle* particle = free.mutable_free_scene()->add_particles();
  particle->set_radius(1e-3);
  particle->mutable_position()->set_z(1e-2);
  particle->mutable_velocity()->set_x(1e-3);
  for (const int ranks : {1, 2, 3}) {
    free.set_ranks(ranks);
    const v1::Job job = Submit(free, "", &status);
    EXPECT_TRUE(status.ok()) << ranks << " ranks: " << status.error_message();
    EXPECT_EQ(job.spec().ranks(), ranks);  // a free scene has no effective spec
  }
  free.set_ranks(0);
  Submit(free, "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("1 to 3 (this server's max-ranks-per-job)"));
  free.set_ranks(4);
  Submit(free, "", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(),
              HasSubstr("ranks: 4 MPI ranks exceed this server's limit of 3"));
}

// Rolling resistance (a contact model) runs on one rank only: more are
// refused at the submit, whatever the scene, rather than failing every rank.
TEST_F(RanksTest, RollingFrictionTakesOneRankOnly) {
  options_.runner.workers = 0;
  StartDaemon();
  grpc::Status status;
  v1::JobSpec gyratory = TinySpec();
  gyratory.mutable_gyratory()->mutable_material()->set_rolling_friction(0.1);
  v1::JobSpec free;
  free.mutable_free_scene()->set_duration(1e-4);
  free.mutable_free_scene()->add_materials()->set_rolling_friction(0.1);
  v1::Particle* particle = free.mutable_free_scene()->add_particles();
  particle->set_radius(1e-3);
  particle->mutable_position()->set_z(1e-2);
  for (v1::JobSpec* spec : {&gyratory, &free}) {
    spec->set_ranks(2);
    Submit(*spec, "", &status);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr("ranks"));
    EXPECT_THAT(status.error_message(), HasSubstr("rolling_friction > 0"));
    spec->set_ranks(1);
    Submit(*spec, "", &status);
    EXPECT_TRUE(status.ok()) << status.error_message();
  }
}

TEST_F(RanksTest, TheEffectiveSpecStatesTheRanks) {
  options_.runner.workers = 0;
  StartDaemon();
  const v1::Job one = Submit(TinySpec());
  EXPECT_FALSE(one.spec().has_ranks());
  ASSERT_TRUE(one.effective_spec().has_ranks());
  EXPECT_EQ(one.effective_spec().ranks(), 1);
  v1::JobSpec spec = TinySpec();
  spec.set_ranks(3);
  const v1::Job three = Submit(spec);
  EXPECT_EQ(three.effective_spec().ranks(), 3);
  v1::Job listed;
  ASSERT_TRUE(GetJob(three.id(), &listed).ok());
  EXPECT_EQ(listed.effective_spec().ranks(), 3);
}

// A sweep's points keep the base's ranks.
TEST_F(RanksTest, ASweepsPointsKeepTheBasesRanks) {
  options_.runner.workers = 0;
  StartDaemon();
  v1::SubmitSweepRequest request;
  *request.mutable_spec()->mutable_base() = TinySpec();
  request.mutable_spec()->mutable_base()->set_ranks(2);
  request.mutable_spec()->add_pressures_kpa(10);
  request.mutable_spec()->add_pressures_kpa(20);
  v1::Sweep sweep;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->SubmitSweep(&context, request, &sweep).ok());
  ASSERT_EQ(sweep.job_ids_size(), 2);
  for (const std::string& id : sweep.job_ids()) {
    v1::Job job;
    ASSERT_TRUE(GetJob(id, &job).ok());
    EXPECT_EQ(job.effective_spec().ranks(), 2);
  }
}

class RanksLeaseTest : public RanksTest {
 protected:
  void SetUp() override {
    RanksTest::SetUp();
    options_.runner.workers = 0;
    options_.worker_listen = "127.0.0.1:0";
  }

  std::shared_ptr<grpc::Channel> WorkerChannel() {
    return grpc::CreateChannel("127.0.0.1:" + std::to_string(daemon_->worker_port()),
                               grpc::InsecureChannelCredentials());
  }

  static v1::WorkerIdentity Identity(const std::string& id, int ranks) {
    v1::WorkerIdentity identity;
    identity.set_worker_id(id);
    identity.set_host("test");
    identity.set_ranks(ranks);
    return identity;
  }
};

// A worker is given only jobs of as many ranks as it runs (0, as from an
// older worker, meaning 1), in the queue's order among those.
TEST_F(RanksLeaseTest, AWorkerLeasesOnlyJobsOfItsRanks) {
  StartDaemon();
  v1::JobSpec two = TinySpec(5);
  two.set_ranks(2);
  const std::string two_id = Submit(two).id();
  const std::string one_id = Submit(TinySpec(5)).id();

  worker::LeaseClient three_ranks(WorkerChannel(), "", Identity("w3", 3));
  EXPECT_FALSE(three_ranks.Lease().has_value());

  worker::LeaseClient one_rank(WorkerChannel(), "", Identity("w1", 0));
  const std::optional<v1::LeaseJobResponse> first = one_rank.Lease();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->job_id(), one_id);
  one_rank.Finish(v1::FinishJobRequest::RELEASED, {}, "");

  worker::LeaseClient two_ranks(WorkerChannel(), "", Identity("w2", 2));
  const std::optional<v1::LeaseJobResponse> second = two_ranks.Lease();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->job_id(), two_id);
  EXPECT_EQ(second->spec().ranks(), 2);
  v1::Job running;
  ASSERT_TRUE(GetJob(two_id, &running).ok());
  EXPECT_EQ(running.state(), v1::Job::RUNNING);
  EXPECT_EQ(running.placement(), "worker w2");
  two_ranks.Finish(v1::FinishJobRequest::RELEASED, {}, "");
}

// A lease the daemon never granted is refused (the worker gives up: it
// cannot take a job that is not its).
TEST_F(RanksLeaseTest, AGrantedLeaseThatWasNeverGrantedIsRefused) {
  StartDaemon();
  Submit(TinySpec(5));
  worker::LeaseClient client(WorkerChannel(), "", Identity("w1", 1));
  EXPECT_THROW(client.Lease("no-such-lease"), worker::FatalError);
  // The queued job was not touched.
  v1::ListJobsRequest list;
  v1::ListJobsResponse listed;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->ListJobs(&context, list, &listed).ok());
  ASSERT_EQ(listed.jobs_size(), 1);
  EXPECT_EQ(listed.jobs(0).state(), v1::Job::QUEUED);
}

// Without mpirun (a path that does not exist), a job of 2 ranks on the
// local pool FAILS at once saying what is missing, rather than waiting or
// being retried.
TEST_F(RanksTest, WithoutMpirunAMultiRankJobFailsSayingWhy) {
  options_.runner.workers = 1;
  options_.mpi.mpirun = "/nonexistent/mpirun";
  StartDaemon();
  v1::JobSpec spec = TinySpec();
  spec.set_ranks(2);
  const v1::Job done = WaitFor(Submit(spec).id(), Finished, 30);
  EXPECT_EQ(done.state(), v1::Job::FAILED);
  EXPECT_THAT(done.failure_reason(), HasSubstr("/nonexistent/mpirun"));
  EXPECT_THAT(done.failure_reason(), HasSubstr("cannot be started"));
  // One rank is unaffected.
  EXPECT_EQ(WaitFor(Submit(TinySpec()).id(), Finished, 60).state(), v1::Job::SUCCEEDED);
}

// A Slurm worker job's ranks come back from squeue in its comment.
TEST(SqueueRanksTest, AWorkerJobsRanksAreReadFromItsComment) {
  const std::vector<SlurmJob> jobs =
      ParseSqueue("12|RUNNING|None|vm|" + RanksComment(2) +
                  "\n13|PENDING|Resources||(null)\n14|RUNNING|None|vm\n");
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_EQ(jobs[0].ranks, 2);
  EXPECT_EQ(jobs[0].nodes, "vm");
  EXPECT_EQ(jobs[1].ranks, 1);
  EXPECT_EQ(jobs[2].ranks, 1);
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
