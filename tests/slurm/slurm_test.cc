// gyrocompd --slurm against a real one-node Slurm cluster (slurmctld,
// slurmd and munged on this machine, started and stopped by
// tests/slurm/slurm_cluster.sh for each test process, as root), with the
// real gyrocompd, gyrocomp-worker and gyrocomp binaries. Jobs are the
// daemon tests' tiny ones. Where Slurm is not installed, or not as root,
// every test is skipped saying why; deploy/setup.sh installs it, and CI
// runs these as root.
//
// Each ends with every job SUCCEEDED and its curve (samples and gyration
// rows) identical to the local pool's run of the same spec.
#include <gmock/gmock.h>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "daemon/slurm_commands.h"
#include "daemon_fixture.h"
#include "daemon_process.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using Clock = std::chrono::steady_clock;

std::string g_skip_reason;
std::filesystem::path g_cluster;

std::string Script() { return std::string(GYROCOMP_SOURCE_DIR) + "/tests/slurm/slurm_cluster.sh"; }

class SlurmEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    CommandResult check = RunCommand({"bash", Script(), "check"});
    if (check.exit_code == 77) {
      g_skip_reason = check.err;
      return;
    }
    ASSERT_EQ(check.exit_code, 0) << check.err;
    g_cluster =
        std::filesystem::temp_directory_path() / ("gyrocomp-slurm-" + std::to_string(::getpid()));
    const CommandResult started = RunCommand({"bash", Script(), "start", g_cluster.string()}, 60);
    ASSERT_EQ(started.exit_code, 0) << started.out << started.err;
    // gyrocompd's sbatch, squeue and scancel find the cluster by it.
    setenv("SLURM_CONF", (g_cluster / "slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    if (g_cluster.empty()) return;
    RunCommand({"scancel", "--full", "--user=root"});
    std::this_thread::sleep_for(std::chrono::seconds(1));
    RunCommand({"bash", Script(), "stop", g_cluster.string()}, 60);
    std::filesystem::remove_all(g_cluster);
  }
};

const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new SlurmEnvironment);

// The sweep's base: a tiny job, ~2 s of preparation and `duration` of stage IV.
v1::JobSpec Base(double duration) { return TinySpec(duration, 0.002); }

std::vector<std::string> CurveOf(const v1::JobResult& result) {
  std::vector<std::string> curve;
  for (const auto& sample : result.gyratory().samples())
    curve.push_back(sample.SerializeAsString());
  for (const auto& row : result.gyratory().gyrations()) curve.push_back(row.SerializeAsString());
  return curve;
}

class SlurmTest : public DaemonTest {
 protected:
  void SetUp() override {
    if (!g_skip_reason.empty()) GTEST_SKIP() << "Slurm cannot run here: " << g_skip_reason;
    DaemonTest::SetUp();
    job_name_ = "gyrocomp-test-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name();
  }

  void TearDown() override {
    if (!g_skip_reason.empty()) return;
    daemon_process_.reset();
    RunCommand({"scancel", "--full", "--name=" + job_name_});
    DaemonTest::TearDown();
  }

  std::vector<std::string> Args(int port, int worker_port) const {
    return {"--listen",
            "127.0.0.1:" + std::to_string(port),
            "--data-dir",
            dir_.string(),
            "--checkpoint-interval-s",
            "0.2",
            "--worker-listen",
            "127.0.0.1:" + std::to_string(worker_port),
            "--lease-ttl-s",
            "3",
            "--slurm",
            "--slurm-max-workers",
            "2",
            "--slurm-cpus-per-worker",
            "1",
            "--slurm-time",
            "10:00",
            "--slurm-job-name",
            job_name_,
            "--slurm-worker",
            GYROCOMP_WORKER_PATH,
            "--slurm-script",
            std::string(GYROCOMP_SOURCE_DIR) + "/deploy/slurm/gyrocomp-worker.sbatch",
            "--slurm-worker-args",
            "--idle-exit-s 30 --poll-interval-s 0.2",
            "--slurm-poll-s",
            "0.5",
            "--slurm-idle-s",
            "1"};
  }

  // Starts (or restarts, on the same ports) gyrocompd --slurm as a process.
  void StartSlurmDaemon() {
    const std::filesystem::path log = dir_ / ("gyrocompd" + std::to_string(starts_++) + ".log");
    daemon_process_ = std::make_unique<Process>(Args(port_, worker_port_), log);
    port_ = daemon_process_->Port();
    ASSERT_GT(port_, 0) << ReadLog(log);
    if (worker_port_ == 0) {
      const std::regex line(R"(\(worker port (\d+)\))");
      std::smatch match;
      const std::string text = ReadLog(log);
      ASSERT_TRUE(std::regex_search(text, match, line)) << text;
      worker_port_ = std::stoi(match[1]);
    }
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port_),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::CompactionService::NewStub(channel_);
  }

  std::string Logs() const {
    std::string all;
    for (int i = 0; i < starts_; ++i)
      all += ReadLog(dir_ / ("gyrocompd" + std::to_string(i) + ".log"));
    return all;
  }

  // This test's Slurm jobs: id -> state.
  std::map<std::string, SlurmJob> SlurmJobs() const {
    const CommandResult listed =
        RunCommand({"squeue", "--noheader", "--states=all", "--name=" + job_name_,
                    std::string("--format=") + kSqueueFormat});
    EXPECT_EQ(listed.exit_code, 0) << listed.err;
    std::map<std::string, SlurmJob> jobs;
    for (SlurmJob& job : ParseSqueue(listed.out)) jobs[job.id] = job;
    return jobs;
  }

  int ActiveSlurmJobs() const {
    int active = 0;
    for (const auto& [id, job] : SlurmJobs()) active += SlurmJobActive(job.state) ? 1 : 0;
    return active;
  }

  // Waits until a job runs on a Slurm worker with samples stored; its
  // placement names the worker ("worker HOST:PID (Slurm job N, ...)").
  v1::Job WaitRunningOnSlurm(const std::string& id, double timeout_s = 150) {
    return WaitFor(
        id,
        [](const v1::Job& job) {
          return job.state() == v1::Job::RUNNING && job.progress().samples() > 5 &&
                 job.placement().find("Slurm job") != std::string::npos;
        },
        timeout_s);
  }

  static std::string SlurmJobOf(const v1::Job& job) {
    std::smatch match;
    const std::regex pattern(R"(Slurm job (\d+))");
    return std::regex_search(job.placement(), match, pattern) ? match[1].str() : "";
  }

  static int WorkerPidOf(const v1::Job& job) {
    std::smatch match;
    const std::regex pattern(R"(worker [^: ]+:(\d+))");
    return std::regex_search(job.placement(), match, pattern) ? std::stoi(match[1]) : 0;
  }

  std::vector<std::string> Curve(const std::string& id) {
    v1::GetResultRequest request;
    request.set_job_id(id);
    v1::JobResult result;
    grpc::ClientContext context;
    const grpc::Status status = stub_->GetResult(&context, request, &result);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return CurveOf(result);
  }

  // The local pool's curves for these specs: the real daemon in-process
  // with two local workers and no Slurm, in a folder of its own.
  static std::vector<std::vector<std::string>> LocalPoolCurves(
      const std::vector<v1::JobSpec>& specs) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("gyrocomp-slurm-local-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    DaemonOptions options;
    options.listen = "127.0.0.1:0";
    options.database_path = (dir / "jobs.sqlite").string();
    options.runner.workers = 2;
    std::vector<std::vector<std::string>> curves;
    {
      Daemon local(options);
      local.Start();
      auto stub = v1::CompactionService::NewStub(grpc::CreateChannel(
          "127.0.0.1:" + std::to_string(local.port()), grpc::InsecureChannelCredentials()));
      std::vector<std::string> ids;
      for (const v1::JobSpec& spec : specs) {
        v1::SubmitJobRequest request;
        *request.mutable_spec() = spec;
        v1::Job job;
        grpc::ClientContext context;
        EXPECT_TRUE(stub->SubmitJob(&context, request, &job).ok());
        ids.push_back(job.id());
      }
      for (const std::string& id : ids) {
        for (;;) {
          v1::GetJobRequest get;
          get.set_job_id(id);
          v1::Job job;
          grpc::ClientContext context;
          EXPECT_TRUE(stub->GetJob(&context, get, &job).ok());
          if (Finished(job)) {
            EXPECT_EQ(job.state(), v1::Job::SUCCEEDED) << job.failure_reason();
            break;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        v1::GetResultRequest request;
        request.set_job_id(id);
        v1::JobResult result;
        grpc::ClientContext context;
        EXPECT_TRUE(stub->GetResult(&context, request, &result).ok());
        curves.push_back(CurveOf(result));
      }
      local.Shutdown();
    }
    std::filesystem::remove_all(dir);
    return curves;
  }

  // Every job SUCCEEDED with the local pool's curve for its spec.
  void ExpectLocalPoolBits(const std::vector<std::string>& ids,
                           const std::vector<v1::JobSpec>& specs, double timeout_s = 200) {
    for (const std::string& id : ids) {
      const v1::Job job = WaitFor(id, Finished, timeout_s);
      ASSERT_EQ(job.state(), v1::Job::SUCCEEDED) << id << ": " << job.failure_reason() << "\n"
                                                 << Logs();
    }
    const std::vector<std::vector<std::string>> local = LocalPoolCurves(specs);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const std::vector<std::string> curve = Curve(ids[i]);
      ASSERT_FALSE(curve.empty());
      ASSERT_EQ(curve.size(), local[i].size()) << ids[i];
      for (std::size_t k = 0; k < curve.size(); ++k) {
        ASSERT_EQ(curve[k], local[i][k])
            << ids[i] << " row " << k << " (samples, then gyration rows)";
      }
    }
  }

  std::vector<std::string> SubmitAll(const std::vector<v1::JobSpec>& specs) {
    std::vector<std::string> ids;
    for (const v1::JobSpec& spec : specs) ids.push_back(Submit(spec).id());
    return ids;
  }

  bool WaitUntil(const std::function<bool()>& done, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return done();
  }

  std::string job_name_;
  std::unique_ptr<Process> daemon_process_;
  int port_ = 0;
  int worker_port_ = 0;
  int starts_ = 0;
};

// A 4-point sweep submitted with the CLI and watched with --watch: each
// point runs on a Slurm worker and gives the local pool's bits; the workers
// are scancelled when the queue drains.
TEST_F(SlurmTest, SweepThroughSlurmWorkersGivesTheLocalPoolsBits) {
  StartSlurmDaemon();
  const std::filesystem::path spec_file = dir_ / "base.json";
  {
    std::ofstream out(spec_file);
    std::string json;
    google::protobuf::util::JsonPrintOptions options;
    ASSERT_TRUE(google::protobuf::util::MessageToJsonString(Base(0.03), &json, options).ok());
    out << json;
  }
  const std::string command = std::string(GYROCOMP_PATH) +
                              " --address 127.0.0.1:" + std::to_string(port_) + " sweep --spec " +
                              spec_file.string() +
                              " --pressure 10kPa,12kPa,15kPa,20kPa --watch --poll 0.2 > " +
                              (dir_ / "watch.txt").string() + " 2>&1";
  const auto start = Clock::now();
  ASSERT_EQ(std::system(command.c_str()), 0) << ReadLog(dir_ / "watch.txt") << Logs();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const std::string watched = ReadLog(dir_ / "watch.txt");
  // The same progress lines as from the local pool, through the running ones.
  EXPECT_THAT(watched, ::testing::ContainsRegex("[12] running"));
  EXPECT_THAT(watched, ::testing::HasSubstr("4/4 done (4 succeeded, 0 failed, 0 cancelled)"));

  v1::ListJobsResponse listed;
  {
    v1::ListJobsRequest request;
    request.set_view(v1::JOB_VIEW_FULL);
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->ListJobs(&context, request, &listed).ok());
  }
  ASSERT_EQ(listed.jobs_size(), 4);
  std::vector<std::string> ids;
  std::vector<v1::JobSpec> specs;
  for (const v1::Job& job : listed.jobs()) {
    ids.push_back(job.id());
    specs.push_back(job.spec());
  }
  const std::string logs = Logs();
  for (const std::string& id : ids) {
    EXPECT_THAT(logs, ::testing::ContainsRegex("job " + id +
                                               ": leased to worker .* \\(Slurm job [0-9]+\\)"));
  }
  EXPECT_THAT(logs, ::testing::HasSubstr("slurm: submitted worker job"));
  ExpectLocalPoolBits(ids, specs);
  // Drained: no worker job left waiting or running.
  EXPECT_TRUE(WaitUntil([&] { return ActiveSlurmJobs() == 0; }, 20)) << Logs();
  std::cout << "sweep of 4 points through 2 Slurm workers: " << seconds << " s\n";
}

std::vector<v1::JobSpec> TwoSpecs() {
  v1::JobSpec a = Base(0.25);
  v1::JobSpec b = Base(0.25);
  b.mutable_gyratory()->set_pressure_kpa(20);
  return {a, b};
}

// scancel of a worker's Slurm job mid-run: the worker checkpoints and hands
// the job back (SIGTERM), another worker resumes it.
TEST_F(SlurmTest, ScancelOfAWorkerMidJobResumesElsewhere) {
  StartSlurmDaemon();
  const std::vector<v1::JobSpec> specs = TwoSpecs();
  const std::vector<std::string> ids = SubmitAll(specs);
  const v1::Job running = WaitRunningOnSlurm(ids[0]);
  const std::string slurm_job = SlurmJobOf(running);
  ASSERT_FALSE(slurm_job.empty()) << running.placement();
  ASSERT_EQ(RunCommand({"scancel", slurm_job}).exit_code, 0);
  ExpectLocalPoolBits(ids, specs);
  EXPECT_THAT(Logs(), ::testing::HasSubstr("which was stopping"));
  EXPECT_THAT(Logs(), ::testing::ContainsRegex("job " + ids[0] +
                                               ": leased to .*resuming from its checkpoint"));
}

// kill -9 of a worker: its Slurm job ends, the lease is ended, the job
// resumes from its last checkpoint on another worker.
TEST_F(SlurmTest, KillNineOfAWorkerResumesFromTheCheckpoint) {
  StartSlurmDaemon();
  const std::vector<v1::JobSpec> specs = TwoSpecs();
  const std::vector<std::string> ids = SubmitAll(specs);
  const v1::Job running = WaitRunningOnSlurm(ids[0]);
  const int pid = WorkerPidOf(running);
  ASSERT_GT(pid, 0) << running.placement();
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  // Queued again, saying why, before it runs again.
  ExpectLocalPoolBits(ids, specs);
  EXPECT_THAT(Logs(), ::testing::ContainsRegex("job " + ids[0] +
                                               ": leased to .*resuming from its checkpoint"));
}

// kill -9 of gyrocompd while Slurm workers run: the restarted daemon takes
// its Slurm jobs back (by name) and every job ends as if uninterrupted.
TEST_F(SlurmTest, KillNineOfGyrocompdReattachesToItsSlurmWorkers) {
  StartSlurmDaemon();
  const std::vector<v1::JobSpec> specs = TwoSpecs();
  const std::vector<std::string> ids = SubmitAll(specs);
  WaitRunningOnSlurm(ids[0]);
  const int active_before = ActiveSlurmJobs();
  EXPECT_GE(active_before, 1);
  daemon_process_->Signal(SIGKILL);
  EXPECT_EQ(daemon_process_->Wait(), -SIGKILL);
  StartSlurmDaemon();  // the same ports
  ExpectLocalPoolBits(ids, specs);
  const std::string restarted = ReadLog(dir_ / "gyrocompd1.log");
  EXPECT_THAT(restarted, ::testing::HasSubstr("re-attached to"));
  EXPECT_THAT(restarted, ::testing::HasSubstr("was RUNNING when the daemon stopped"));
  // No more worker jobs than the most allowed were ever submitted at once:
  // the restart took the old ones back instead of adding two more.
  EXPECT_LE(static_cast<int>(SlurmJobs().size()), 4) << Logs();
}

// CancelJob of a job on a Slurm worker: the job is CANCELLED and its
// worker's Slurm job is cancelled too.
TEST_F(SlurmTest, CancelJobStopsTheSlurmJob) {
  StartSlurmDaemon();
  const std::string id = Submit(Base(5)).id();
  const v1::Job running = WaitRunningOnSlurm(id);
  const std::string slurm_job = SlurmJobOf(running);
  ASSERT_FALSE(slurm_job.empty());
  EXPECT_THAT(running.placement(), ::testing::HasSubstr("RUNNING on"));
  v1::CancelJobRequest cancel;
  cancel.set_job_id(id);
  v1::Job job;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelJob(&context, cancel, &job).ok());
  EXPECT_EQ(WaitFor(id, Finished, 10).state(), v1::Job::CANCELLED);
  EXPECT_TRUE(WaitUntil(
      [&] {
        const auto jobs = SlurmJobs();
        const auto found = jobs.find(slurm_job);
        return found != jobs.end() && found->second.state == "CANCELLED";
      },
      20))
      << Logs();
  EXPECT_THAT(Logs(), ::testing::HasSubstr("cancelled worker job " + slurm_job));
}

// A job with ranks 2: gyrocompd submits a worker job of 2 tasks that starts
// the worker with srun (2 MPI ranks), which alone takes it; the curve is
// the local pool's for the same spec on one rank, and the worker job is
// cancelled once the queue drains. Needs the build's MPI (and Slurm's pmix).
TEST_F(SlurmTest, AJobOfTwoRanksRunsOnAWorkerJobOfTwoTasksThroughSrun) {
#ifndef GYROCOMP_HAVE_MPI
  GTEST_SKIP() << "built without MPI: gyrocomp-worker runs one rank only";
#endif
  StartSlurmDaemon();
  const v1::JobSpec one = Base(0.03);
  v1::JobSpec two = one;
  two.set_ranks(2);
  const std::string id = Submit(two).id();
  const v1::Job done = WaitFor(id, Finished, 200);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason() << "\n" << Logs();
  ExpectLocalPoolBits({id}, {one});
  const std::string logs = Logs();
  EXPECT_THAT(logs, ::testing::HasSubstr("2 MPI ranks of 1 CPUs"));
  EXPECT_THAT(logs, ::testing::ContainsRegex("job " + id +
                                             ": leased to worker .* \\(Slurm job [0-9]+\\)"));
  bool two_tasks = false;
  for (const auto& [slurm_id, job] : SlurmJobs()) two_tasks = two_tasks || job.ranks == 2;
  EXPECT_TRUE(two_tasks) << logs;
  EXPECT_TRUE(WaitUntil([&] { return ActiveSlurmJobs() == 0; }, 30)) << Logs();
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
