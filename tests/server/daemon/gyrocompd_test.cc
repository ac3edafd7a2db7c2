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

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

// A gyrocompd child with its log (stdout and stderr) in a file.
class Process {
 public:
  Process(const std::vector<std::string>& args, const std::filesystem::path& log) : log_(log) {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> argv;
      std::string path = GYROCOMPD_PATH;
      argv.push_back(path.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(path.c_str(), argv.data());
      _exit(127);
    }
  }
  ~Process() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      Wait();
    }
  }

  // The port from the "listening on" line, waiting up to 10 s for it.
  int Port() {
    const std::regex line(R"(\(port (\d+)\))");
    for (int i = 0; i < 500; ++i) {
      std::ifstream in(log_);
      std::stringstream text;
      text << in.rdbuf();
      std::smatch match;
      const std::string s = text.str();
      if (std::regex_search(s, match, line)) return std::stoi(match[1]);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return 0;
  }

  void Signal(int signal) { kill(pid_, signal); }

  // The exit status, or -signal if it was killed.
  int Wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
};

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

std::string ReadLog(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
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

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
