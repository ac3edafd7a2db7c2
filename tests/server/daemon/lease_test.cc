// The lease protocol (worker.proto) against the real daemon in-process, a
// real worker port on loopback and the real gyrocomp-worker client code:
// a remote worker's run gives the local pool's bits; a lease that runs out
// puts the job back in the queue, from its checkpoint; a late report on an
// expired lease is refused; a cancel ends the lease at once. No Slurm here
// (tests/slurm/ has the cluster tests).
#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/job_execution.h"
#include "daemon/slurm_commands.h"
#include "daemon_fixture.h"
#include "gyrocomp/v1/worker.grpc.pb.h"
#include "lease_client.h"

namespace gyrocomp::server::daemon::testing {
namespace {

class LeaseTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.runner.workers = 0;  // remote workers only
    options_.worker_listen = "127.0.0.1:0";
    options_.remote.lease_ttl_s = 1;
    options_.remote.reap_interval_s = 0.05;
    options_.runner.checkpoint_interval_s = 0.2;
    options_.remote.checkpoint_interval_s = 0.2;
  }

  std::shared_ptr<grpc::Channel> WorkerChannel() {
    return grpc::CreateChannel("127.0.0.1:" + std::to_string(daemon_->worker_port()),
                               grpc::InsecureChannelCredentials());
  }

  static v1::WorkerIdentity Identity(const std::string& id) {
    v1::WorkerIdentity identity;
    identity.set_worker_id(id);
    identity.set_host("test");
    return identity;
  }

  // Leases with the worker's client until a job comes (the submit is async).
  static v1::LeaseJobResponse LeaseOne(worker::LeaseClient& client) {
    for (int i = 0; i < 500; ++i) {
      if (std::optional<v1::LeaseJobResponse> lease = client.Lease()) return *lease;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "no lease";
    return {};
  }

  // A fresh daemon (an empty data folder) with `workers` local workers.
  void RestartEmpty(int workers) {
    StopDaemon();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    options_.runner.workers = workers;
    StartDaemon();
  }

  // Runs `spec` on the local pool of a fresh daemon; its job id once it succeeded.
  std::string RunOnTheLocalPool(const v1::JobSpec& spec) {
    RestartEmpty(1);
    const std::string id = Submit(spec).id();
    EXPECT_EQ(WaitFor(id, Finished, 60).state(), v1::Job::SUCCEEDED);
    return id;
  }

  // Each sample's fraction done as WatchJob streams it, in index order.
  std::vector<double> Fractions(const std::string& job_id) {
    v1::WatchJobRequest request;
    request.set_job_id(job_id);
    grpc::ClientContext context;
    auto reader = stub_->WatchJob(&context, request);
    std::vector<double> fractions;
    v1::JobEvent event;
    while (reader->Read(&event)) {
      if (event.has_sample()) fractions.push_back(event.sample().fraction_done());
    }
    EXPECT_TRUE(reader->Finish().ok());
    return fractions;
  }
};

// Runs a leased job as gyrocomp-worker does; `stop_after_samples` > 0 makes
// it vanish (no more calls, no FinishJob) once that many samples are reported.
void RunLeased(worker::LeaseClient& client, const v1::LeaseJobResponse& lease,
               std::atomic<bool>& stopping, bool finish = true) {
  ExecutionOptions options;
  options.checkpoint_interval_s = lease.checkpoint_interval_s();
  const ExecutionOutcome outcome =
      ExecuteJob(lease.spec(), lease.checkpoint().empty() ? nullptr : &lease.checkpoint(),
                 lease.first_sample_index(), client, options, stopping);
  if (!finish) return;
  client.Finish(outcome.failure.empty() ? (outcome.cancelled ? v1::FinishJobRequest::CANCELLED
                                                             : v1::FinishJobRequest::SUCCEEDED)
                                        : v1::FinishJobRequest::FAILED,
                outcome.result, outcome.failure);
}

TEST_F(LeaseTest, RemoteRunMatchesTheLocalPoolBitForBit) {
  const v1::JobSpec spec = TinySpec(0.03, 0.002);
  // The local pool's curve first.
  const std::vector<std::string> local = Curve(RunOnTheLocalPool(spec));
  RestartEmpty(0);
  const std::string id = Submit(spec).id();
  worker::LeaseClient client(WorkerChannel(), "", Identity("w1"));
  const v1::LeaseJobResponse lease = LeaseOne(client);
  EXPECT_EQ(lease.job_id(), id);
  v1::Job running;
  ASSERT_TRUE(GetJob(id, &running).ok());
  EXPECT_EQ(running.state(), v1::Job::RUNNING);
  EXPECT_EQ(running.placement(), "worker w1");
  std::atomic<bool> stopping{false};
  RunLeased(client, lease, stopping);
  const v1::Job done = WaitFor(id, Finished, 10);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason();
  EXPECT_EQ(done.placement(), "");
  EXPECT_EQ(Curve(id), local);
}

// Snapshots a remote worker takes reach the daemon's store as the local
// pool's do: the same ones, the same bytes.
TEST_F(LeaseTest, ARemoteRunsSnapshotsAreTheLocalPoolsBytes) {
  v1::JobSpec spec = TinySpec(0.03, 0.002);
  spec.mutable_gyratory()->add_snapshot_times(0.01);
  spec.mutable_gyratory()->set_snapshot_stages(true);
  const std::vector<std::string> local = Snapshots(RunOnTheLocalPool(spec));
  ASSERT_EQ(local.size(), 4u);  // the ends of fill, settle and tilt, and t = 0.01 s
  RestartEmpty(0);
  const std::string id = Submit(spec).id();
  worker::LeaseClient client(WorkerChannel(), "", Identity("w1"));
  const v1::LeaseJobResponse lease = LeaseOne(client);
  std::atomic<bool> stopping{false};
  RunLeased(client, lease, stopping);
  ASSERT_EQ(WaitFor(id, Finished, 10).state(), v1::Job::SUCCEEDED);
  EXPECT_EQ(Snapshots(id), local);
}

// A report that is not a snapshot is refused naming the field, and the
// lease goes on.
TEST_F(LeaseTest, AReportThatIsNotASnapshotIsRefused) {
  options_.runner.workers = 0;
  StartDaemon();
  Submit(TinySpec(5, 0.002));
  worker::LeaseClient client(WorkerChannel(), "", Identity("w1"));
  const v1::LeaseJobResponse lease = LeaseOne(client);
  auto stub = v1::WorkerService::NewStub(WorkerChannel());
  v1::ReportSnapshotRequest request;
  request.mutable_lease()->set_lease_id(lease.lease_id());
  request.mutable_lease()->set_job_id(lease.job_id());
  request.set_snapshot("\xff\xff not a message");
  v1::LeaseStatus status;
  grpc::ClientContext context;
  const grpc::Status refused = stub->ReportSnapshot(&context, request, &status);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(refused.error_message().find("snapshot"), std::string::npos) << refused.error_message();
  v1::HeartbeatRequest beat;
  *beat.mutable_lease() = request.lease();
  grpc::ClientContext c;
  EXPECT_TRUE(stub->Heartbeat(&c, beat, &status).ok());
}

TEST_F(LeaseTest, AnExpiredLeaseRequeuesFromTheCheckpointAndItsLateReportIsRefused) {
  StartDaemon();
  v1::JobSpec spec = TinySpec(0.06, 0.002);
  // Never reached: the fraction done then counts phi from sample 0, which
  // the daemon must read back for the resumed worker's samples.
  spec.mutable_gyratory()->set_target_solid_fraction(0.7);
  const std::string id = Submit(spec).id();
  // Worker 1 runs until a checkpoint is stored, then goes silent (as kill -9).
  auto first = std::make_unique<worker::LeaseClient>(WorkerChannel(), "", Identity("w1"));
  const v1::LeaseJobResponse lease = LeaseOne(*first);
  struct Vanishing final : RunReporter {
    worker::LeaseClient& inner;
    bool checkpointed = false;
    explicit Vanishing(worker::LeaseClient& c) : inner(c) {}
    void Samples(std::int64_t first_index, const std::vector<std::string>& s) override {
      inner.Samples(first_index, s);
    }
    void Stage(const core::StageReport& stage) override { inner.Stage(stage); }
    void Checkpoint(const std::string& state, std::int64_t count) override {
      inner.Checkpoint(state, count);
      checkpointed = true;
    }
    bool CancelRequested() override { return checkpointed; }  // vanish after the checkpoint
    void Snapshot(const core::Snapshot& snapshot) override { inner.Snapshot(snapshot); }
  } vanishing(*first);
  std::atomic<bool> stopping{false};
  ExecutionOptions options;
  options.checkpoint_interval_s = 0.05;
  options.cancel_poll_interval_s = 0;
  ExecuteJob(lease.spec(), nullptr, 0, vanishing, options, stopping);
  ASSERT_TRUE(vanishing.checkpointed);
  first.reset();  // no more heartbeats

  // The lease runs out: the job is queued again, saying why.
  const v1::Job requeued = WaitFor(
      id, [](const v1::Job& j) { return j.state() == v1::Job::QUEUED; }, 10);
  EXPECT_THAT(requeued.placement(), ::testing::HasSubstr("lease of worker w1 expired"));
  EXPECT_THAT(requeued.placement(), ::testing::HasSubstr("resumes from its checkpoint at"));

  // The late report is refused, naming the lease.
  auto raw = v1::WorkerService::NewStub(WorkerChannel());
  v1::ReportSamplesRequest late;
  late.mutable_lease()->set_lease_id(lease.lease_id());
  late.mutable_lease()->set_job_id(id);
  late.set_first_index(0);
  late.add_samples("x");
  v1::LeaseStatus status;
  grpc::ClientContext context;
  const grpc::Status refused = raw->ReportSamples(&context, late, &status);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(refused.error_message(), ::testing::HasSubstr("is not held"));
  {
    v1::FinishJobRequest finish;
    *finish.mutable_lease() = late.lease();
    finish.set_outcome(v1::FinishJobRequest::SUCCEEDED);
    google::protobuf::Empty empty;
    grpc::ClientContext c2;
    EXPECT_EQ(raw->FinishJob(&c2, finish, &empty).error_code(),
              grpc::StatusCode::FAILED_PRECONDITION);
  }

  // Worker 2 resumes from the checkpoint, and the curve is the uninterrupted one.
  worker::LeaseClient second(WorkerChannel(), "", Identity("w2"));
  const v1::LeaseJobResponse resumed = LeaseOne(second);
  EXPECT_EQ(resumed.job_id(), id);
  EXPECT_GT(resumed.first_sample_index(), 0);
  EXPECT_FALSE(resumed.checkpoint().empty());
  RunLeased(second, resumed, stopping);
  ASSERT_EQ(WaitFor(id, Finished, 10).state(), v1::Job::SUCCEEDED);
  const std::vector<std::string> remote = Curve(id);
  // The daemon gave the workers' samples their fraction done as it took
  // them in, the same as the local pool's run computes.
  const std::vector<double> remote_fractions = Fractions(id);
  ASSERT_EQ(remote_fractions.size(), 31u);
  EXPECT_GT(remote_fractions.back(), 0.9);

  const std::string local = RunOnTheLocalPool(spec);
  EXPECT_EQ(remote, Curve(local));
  EXPECT_EQ(remote_fractions, Fractions(local));
}

TEST_F(LeaseTest, ACancelEndsTheLeaseAtOnce) {
  StartDaemon();
  const std::string id = Submit(TinySpec(5, 0.002)).id();
  worker::LeaseClient client(WorkerChannel(), "", Identity("w1"));
  const v1::LeaseJobResponse lease = LeaseOne(client);
  std::atomic<bool> stopping{false};
  std::thread run([&] { RunLeased(client, lease, stopping, /*finish=*/false); });
  WaitFor(
      id, [](const v1::Job& j) { return j.progress().samples() > 0; }, 30);
  v1::CancelJobRequest cancel;
  cancel.set_job_id(id);
  v1::Job job;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelJob(&context, cancel, &job).ok());
  EXPECT_EQ(WaitFor(id, Finished, 5).state(), v1::Job::CANCELLED);
  run.join();  // the worker saw the lease end and stopped its run
  EXPECT_TRUE(client.lease_lost() || client.CancelRequested());
}

TEST_F(LeaseTest, AWorkerPortBeyondLoopbackNeedsAWorkerToken) {
  options_.worker_listen = "0.0.0.0:0";
  daemon_ = std::make_unique<Daemon>(options_);
  try {
    daemon_->Start();
    FAIL() << "started";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("needs a worker token"));
  }
}

// The worker port with TLS and its own token, the client port plaintext on
// loopback: the worker token leases; a wrong one is refused; the client's
// service is not on the worker port at all.
TEST_F(LeaseTest, TheWorkerPortHasItsOwnTokenOverTls) {
  if (std::system("openssl version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "openssl is not installed; cannot make a test certificate";
  }
  const std::string command =
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 "
      "-subj /CN=localhost -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout '" +
      (dir_ / "key.pem").string() + "' -out '" + (dir_ / "cert.pem").string() + "' > '" +
      (dir_ / "openssl.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  options_.worker_tls_cert_path = (dir_ / "cert.pem").string();
  options_.worker_tls_key_path = (dir_ / "key.pem").string();
  options_.worker_token = "worker-secret";
  StartDaemon();
  const std::string id = Submit(TinySpec()).id();
  std::ifstream in(dir_ / "cert.pem");
  std::stringstream pem;
  pem << in.rdbuf();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = pem.str();
  auto channel = grpc::CreateChannel("localhost:" + std::to_string(daemon_->worker_port()),
                                     grpc::SslCredentials(ssl));
  worker::LeaseClient wrong(channel, "client-token", Identity("w0"));
  try {
    wrong.Lease();
    FAIL() << "a wrong token leased a job";
  } catch (const worker::FatalError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("refused"));
  }
  worker::LeaseClient right(channel, "worker-secret", Identity("w1"));
  const v1::LeaseJobResponse lease = LeaseOne(right);
  EXPECT_EQ(lease.job_id(), id);
  auto client_stub = v1::CompactionService::NewStub(channel);
  v1::GetJobRequest get;
  get.set_job_id(id);
  v1::Job job;
  grpc::ClientContext context;
  context.AddMetadata("authorization", "Bearer worker-secret");
  EXPECT_EQ(client_stub->GetJob(&context, get, &job).error_code(), grpc::StatusCode::UNIMPLEMENTED);
  right.Finish(v1::FinishJobRequest::RELEASED, {}, "");
}

TEST(SqueueTest, ParsesStatesReasonsAndNodes) {
  const std::vector<SlurmJob> jobs =
      ParseSqueue("12|RUNNING|None|vm\n13|PENDING|Resources|\n14|TIMEOUT|TimeLimit|vm\n\n");
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_EQ(jobs[0].id, "12");
  EXPECT_EQ(jobs[0].nodes, "vm");
  EXPECT_EQ(jobs[1].reason, "Resources");
  EXPECT_EQ(jobs[1].nodes, "");
  EXPECT_EQ(jobs[2].state, "TIMEOUT");
  EXPECT_TRUE(SlurmJobActive("PENDING"));
  EXPECT_TRUE(SlurmJobActive("RUNNING"));
  for (const char* ended :
       {"TIMEOUT", "NODE_FAIL", "PREEMPTED", "COMPLETED", "CANCELLED", "FAILED"}) {
    EXPECT_FALSE(SlurmJobActive(ended)) << ended;
  }
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
