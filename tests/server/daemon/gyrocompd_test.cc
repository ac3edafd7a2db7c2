// gyrocompd as a real process: --help, SIGTERM (graceful, exit 0), and a
// kill -9 mid-job after which a restarted daemon resumes the job from its
// last checkpoint and finishes it with every sample exactly once.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.h"
#include "daemon_process.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

class GyrocompdTest : public DaemonTest {
 protected:
  void Connect(int port) {
    ASSERT_GT(port, 0);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::CompactionService::NewStub(channel_);
  }
  std::vector<std::string> Args() const {
    return {"--listen",
            "127.0.0.1:0",
            "--data-dir",
            dir_.string(),
            "--workers",
            "1",
            "--checkpoint-interval-s",
            "0.2"};
  }
};

TEST_F(GyrocompdTest, HelpShowsTheFlagsAndExamples) {
  Process process({"--help"}, dir_ / "help.log");
  EXPECT_EQ(process.Wait(), 0);
  std::ifstream in(dir_ / "help.log");
  std::stringstream text;
  text << in.rdbuf();
  for (const char* flag :
       {"--listen", "--data-dir", "--workers", "--checkpoint-interval-s", "--max-particles",
        "--max-queue", "--max-request-bytes", "--tls-cert", "--tls-key", "--token-file",
        "GYROCOMPD_TOKEN", "--config", "Examples:"}) {
    EXPECT_THAT(text.str(), HasSubstr(flag));
  }
}

TEST_F(GyrocompdTest, SigtermShutsDownGracefullyWithExitZero) {
  Process process(Args(), dir_ / "daemon.log");
  Connect(process.Port());
  const v1::Job job = Submit(TinySpec());
  EXPECT_FALSE(job.id().empty());
  process.Signal(SIGTERM);
  EXPECT_EQ(process.Wait(), 0);
}

TEST_F(GyrocompdTest, AfterKillNineARestartedDaemonResumesTheRunningJob) {
  // ~2 s of stage IV, 151 samples: the kill lands well before the end even
  // on a loaded machine.
  const v1::JobSpec spec = TinySpec(0.3, 0.002);
  std::string id;
  {
    Process first(Args(), dir_ / "first.log");
    Connect(first.Port());
    id = Submit(spec).id();
    // Checkpoints every 0.2 s of wall time; 40 samples is ~0.5 s into stage IV.
    WaitFor(id, [](const v1::Job& j) { return j.progress().samples() >= 40; });
    first.Signal(SIGKILL);
    EXPECT_EQ(first.Wait(), -SIGKILL);
  }
  Process second(Args(), dir_ / "second.log");
  Connect(second.Port());
  const v1::Job done = WaitFor(id, Finished);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason();

  std::ifstream in(dir_ / "second.log");
  std::stringstream log;
  log << in.rdbuf();
  EXPECT_THAT(log.str(), HasSubstr("resuming from its checkpoint"));

  // Every sample once, in time order, as many as an uninterrupted run takes.
  v1::GetResultRequest request;
  request.set_job_id(id);
  v1::JobResult result;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetResult(&context, request, &result).ok());
  EXPECT_EQ(result.gyratory().samples_size(), done.progress().samples());
  EXPECT_EQ(result.gyratory().samples_size(), 151);
  for (int i = 1; i < result.gyratory().samples_size(); ++i) {
    EXPECT_GT(result.gyratory().samples(i).t(), result.gyratory().samples(i - 1).t());
  }
  second.Signal(SIGTERM);
  EXPECT_EQ(second.Wait(), 0);
}

TEST_F(GyrocompdTest, AConfigFileSetsTheSettingsAndFlagsOverrideIt) {
  const std::filesystem::path data = dir_ / "from-config";
  {
    std::ofstream config(dir_ / "gyrocompd.json");
    config << R"({"listen": "127.0.0.1:0", "data-dir": ")" << data.string()
           << R"(", "workers": 3, "max-queue": 7})";
  }
  Process process({"--config", (dir_ / "gyrocompd.json").string(), "--workers", "1"},
                  dir_ / "daemon.log");
  Connect(process.Port());
  EXPECT_FALSE(Submit(TinySpec()).id().empty());
  process.Signal(SIGTERM);
  EXPECT_EQ(process.Wait(), 0);
  EXPECT_TRUE(std::filesystem::exists(data / "jobs.sqlite"));          // the file's data-dir
  EXPECT_THAT(ReadLog(dir_ / "daemon.log"), HasSubstr(" 1 workers"));  // the flag won
}

TEST_F(GyrocompdTest, AConfigFileWithAnUnknownKeyIsRefusedNamingIt) {
  {
    std::ofstream config(dir_ / "bad.json");
    config << R"({"listen": "127.0.0.1:0", "wokers": 2})";
  }
  Process process({"--config", (dir_ / "bad.json").string()}, dir_ / "bad.log");
  EXPECT_EQ(process.Wait(), 64);
  EXPECT_THAT(ReadLog(dir_ / "bad.log"), HasSubstr("unknown key \"wokers\""));
}

TEST_F(GyrocompdTest, ATokenWithoutTlsIsRefusedAtStart) {
  {
    std::ofstream token(dir_ / "token");
    token << "s3cret-token-value\n";
  }
  std::vector<std::string> args = Args();
  args.insert(args.end(), {"--token-file", (dir_ / "token").string()});
  Process process(args, dir_ / "token.log");
  EXPECT_EQ(process.Wait(), 1);
  const std::string log = ReadLog(dir_ / "token.log");
  EXPECT_THAT(log, HasSubstr("needs TLS"));
  EXPECT_THAT(log, ::testing::Not(HasSubstr("s3cret")));  // never logged
}

TEST_F(GyrocompdTest, ASecondDaemonOnTheSameStoreOrPortExitsNonZeroSayingWhy) {
  Process first(Args(), dir_ / "first.log");
  const int port = first.Port();
  ASSERT_GT(port, 0);

  // The same data dir, another port: the store's lock refuses it.
  Process same_store(Args(), dir_ / "same_store.log");
  EXPECT_EQ(same_store.WaitWithin(20), std::optional<int>(1));
  EXPECT_THAT(ReadLog(dir_ / "same_store.log"), HasSubstr("in use by another gyrocompd"));

  // Another data dir, the same port: no SO_REUSEPORT, so the bind fails.
  Process same_port({"--listen", "127.0.0.1:" + std::to_string(port), "--data-dir",
                     (dir_ / "other").string(), "--workers", "1"},
                    dir_ / "same_port.log");
  EXPECT_EQ(same_port.WaitWithin(20), std::optional<int>(1));
  EXPECT_THAT(ReadLog(dir_ / "same_port.log"), HasSubstr("cannot listen on 127.0.0.1:"));

  // The first is still the one answering.
  Connect(port);
  EXPECT_FALSE(Submit(TinySpec()).id().empty());
  first.Signal(SIGTERM);
  EXPECT_EQ(first.Wait(), 0);
}

TEST_F(GyrocompdTest, AnEmptyOrDeletedStoreIsStartedWithAWarning) {
  {
    Process first(Args(), dir_ / "first.log");
    Connect(first.Port());
    Submit(TinySpec());
    first.Signal(SIGTERM);
    EXPECT_EQ(first.Wait(), 0);
  }
  EXPECT_THAT(ReadLog(dir_ / "first.log"), HasSubstr("creating a new, empty one"));
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(dir_ / (std::string("jobs.sqlite") + suffix));
  }
  {
    Process deleted(Args(), dir_ / "deleted.log");
    EXPECT_GT(deleted.Port(), 0);
    deleted.Signal(SIGTERM);
    EXPECT_EQ(deleted.Wait(), 0);
  }
  EXPECT_THAT(ReadLog(dir_ / "deleted.log"), HasSubstr("is missing although a gyrocompd has used"));
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(dir_ / (std::string("jobs.sqlite") + suffix));
  }
  std::ofstream(dir_ / "jobs.sqlite").close();  // zero length
  {
    Process empty(Args(), dir_ / "empty.log");
    EXPECT_GT(empty.Port(), 0);
    empty.Signal(SIGTERM);
    EXPECT_EQ(empty.Wait(), 0);
  }
  EXPECT_THAT(ReadLog(dir_ / "empty.log"), HasSubstr("is empty (0 bytes)"));
}

TEST_F(GyrocompdTest, APlaintextListenBeyondLoopbackWarns) {
  std::vector<std::string> args = Args();
  args[1] = "0.0.0.0:0";
  Process process(args, dir_ / "daemon.log");
  EXPECT_GT(process.Port(), 0);
  process.Signal(SIGTERM);
  EXPECT_EQ(process.Wait(), 0);
  EXPECT_THAT(ReadLog(dir_ / "daemon.log"), HasSubstr("over plaintext: anyone who can reach it"));
  // Loopback does not.
  Process local(Args(), dir_ / "local.log");
  EXPECT_GT(local.Port(), 0);
  local.Signal(SIGTERM);
  EXPECT_EQ(local.Wait(), 0);
  EXPECT_THAT(ReadLog(dir_ / "local.log"), ::testing::Not(HasSubstr("over plaintext:")));
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
