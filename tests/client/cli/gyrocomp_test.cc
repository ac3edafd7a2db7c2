// The real gyrocomp binary, run as a subprocess, against the real gyrocompd
// in-process on 127.0.0.1 (a free port, a temporary SQLite file): every
// command, its exit codes and messages, the CSV and JSON read back and
// compared with GetResult called directly, watch to the end, and watch
// resuming across a daemon restart on the same port and database.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <google/protobuf/util/field_comparator.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include "csv_reader.h"
#include "daemon_fixture.h"

extern char** environ;

namespace gyrocomp::server::daemon::testing {
namespace {

using server::testing::Number;
using server::testing::ParseCsv;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// The exit codes of client/cli/exit_codes.h, spelled out: they are a contract.
constexpr int kOk = 0;
constexpr int kJobFailed = 2;
constexpr int kJobCancelled = 3;
constexpr int kNotFound = 4;
constexpr int kRefused = 5;
constexpr int kUsage = 64;
constexpr int kUnavailable = 69;

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// a == b field by field, NaN equal to NaN (a fit without a solution has
// NaN scores, and they must read back as NaN).
bool SameMessage(const google::protobuf::Message& a, const google::protobuf::Message& b) {
  google::protobuf::util::DefaultFieldComparator comparator;
  comparator.set_treat_nan_as_equal(true);
  google::protobuf::util::MessageDifferencer differencer;
  differencer.set_field_comparator(&comparator);
  return differencer.Compare(a, b);
}

// A gyrocomp child with stdout and stderr in files.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::filesystem::path& out,
        const std::filesystem::path& err)
      : out_(out), err_(err) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    std::vector<std::string> copy = args;
    std::string path = GYROCOMP_PATH;
    std::vector<char*> argv{path.data()};
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    EXPECT_EQ(posix_spawn(&pid_, path.c_str(), &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      Wait();
    }
  }
  // The exit status, or -signal if it was killed.
  int Wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }
  std::string Out() const { return ReadFile(out_); }
  std::string Err() const { return ReadFile(err_); }

 private:
  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
};

struct Outcome {
  int code;
  std::string out;
  std::string err;
};

std::ostream& operator<<(std::ostream& os, const Outcome& r) {
  return os << "exit " << r.code << "\nstdout:\n" << r.out << "\nstderr:\n" << r.err;
}

template <typename Message>
Message ParseJson(const std::string& json) {
  Message message;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &message);
  EXPECT_TRUE(status.ok()) << status.message() << "\n" << json;
  return message;
}

// A port nothing listens on: bound once, then closed.
int ClosedPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  socklen_t length = sizeof address;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

class GyrocompCliTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    ::unsetenv("GYROCOMP_ADDRESS");
    ::unsetenv("GYROCOMP_TOKEN");
    options_.runner.checkpoint_interval_s = 0.2;
  }

  void Start() {
    StartDaemon();
    address_ = "127.0.0.1:" + std::to_string(daemon_->port());
  }

  // gyrocomp --address <the daemon> ARGS..., to the end.
  Outcome Gyrocomp(std::vector<std::string> args, bool with_address = true) {
    if (with_address) args.insert(args.begin(), {"--address", address_});
    const int n = runs_++;
    Child child(args, dir_ / ("out" + std::to_string(n)), dir_ / ("err" + std::to_string(n)));
    const int code = child.Wait();
    return {code, child.Out(), child.Err()};
  }
  std::unique_ptr<Child> Spawn(std::vector<std::string> args) {
    args.insert(args.begin(), {"--address", address_});
    const int n = runs_++;
    return std::make_unique<Child>(args, dir_ / ("out" + std::to_string(n)),
                                   dir_ / ("err" + std::to_string(n)));
  }

  // A spec file, e.g. of TinySpec().
  std::string WriteSpec(const v1::JobSpec& spec, const std::string& name = "spec.json") {
    std::string json;
    EXPECT_TRUE(google::protobuf::util::MessageToJsonString(spec, &json).ok());
    std::ofstream(dir_ / name) << json;
    return (dir_ / name).string();
  }

  v1::JobResult GetResult(const std::string& id) {
    v1::GetResultRequest request;
    request.set_job_id(id);
    v1::JobResult result;
    grpc::ClientContext context;
    EXPECT_TRUE(stub_->GetResult(&context, request, &result).ok());
    return result;
  }

  std::string address_;
  int runs_ = 0;
};

// The flags that make TinySpec().
const std::vector<std::string> kTinyFlags = {
    "--diameter",        "2mm",    "--particles", "150",   "--mold-diameter", "16mm",
    "--speed",           "100rpm", "--pressure",  "10kPa", "--viscosity",     "0cP",
    "--stiffness-scale", "0.005",  "--seed",      "1",     "--duration",      "20ms",
    "--sample-interval", "2ms",    "--load-time", "10ms"};

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST_F(GyrocompCliTest, HelpListsEveryCommandWithExamplesAndTheExitCodes) {
  const Outcome help = Gyrocomp({"--help"}, false);
  EXPECT_EQ(help.code, kOk) << help;
  for (const char* text : {"submit", "watch", "list", "show", "result", "fit", "cancel", "delete",
                           "sweep", "server-info", "Exit codes:", "64", "69", "GYROCOMP_ADDRESS",
                           "--tls-ca", "--token", "Examples:"}) {
    EXPECT_THAT(help.out, HasSubstr(text));
  }
  for (const char* command : {"submit", "watch", "list", "show", "result", "fit", "cancel",
                              "delete", "sweep", "server-info"}) {
    const Outcome r = Gyrocomp({command, "--help"}, false);
    EXPECT_EQ(r.code, kOk) << command << r;
    EXPECT_THAT(r.out, AllOf(HasSubstr("Example"), HasSubstr("Exit codes"))) << command;
  }
  const Outcome sweep_show = Gyrocomp({"sweep", "show", "--help"}, false);
  EXPECT_EQ(sweep_show.code, kOk);
}

TEST_F(GyrocompCliTest, BadFlagsAndUnitsAreUsageErrorsOnOneLineNamingTheFlag) {
  const Outcome unit = Gyrocomp({"submit", "--pressure", "100kpa"}, false);
  EXPECT_EQ(unit.code, kUsage) << unit;
  EXPECT_THAT(unit.err, StartsWith("gyrocomp: error: --pressure '100kpa': unknown unit 'kpa'; "
                                   "accepted units: Pa, kPa, MPa"));
  EXPECT_EQ(std::count(unit.err.begin(), unit.err.end(), '\n'), 1) << unit.err;
  const Outcome bare = Gyrocomp({"submit", "--speed", "30", "--dry-run"}, false);
  EXPECT_EQ(bare.code, kUsage);
  EXPECT_THAT(bare.err, AllOf(HasSubstr("--speed '30'"), HasSubstr("rpm, rad/s, Hz")));
  EXPECT_EQ(Gyrocomp({"submit", "--no-such-flag"}, false).code, kUsage);
  EXPECT_EQ(Gyrocomp({"frobnicate"}, false).code, kUsage);
  EXPECT_EQ(Gyrocomp({}, false).code, kUsage);
  EXPECT_EQ(Gyrocomp({"show"}, false).code, kUsage);  // the id is required
  EXPECT_EQ(Gyrocomp({"list", "--state", "done"}, false).code, kUsage);
  const Outcome spec = Gyrocomp({"submit", "--spec", (dir_ / "missing.json").string()}, false);
  EXPECT_EQ(spec.code, kUsage);
  EXPECT_THAT(spec.err, HasSubstr("missing.json': no such file"));
  std::ofstream(dir_ / "typo.json") << R"({"gyratory": {"presure_kpa": 1}})";
  const Outcome typo = Gyrocomp({"submit", "--spec", (dir_ / "typo.json").string()}, false);
  EXPECT_EQ(typo.code, kUsage);
  EXPECT_THAT(typo.err, HasSubstr("presure_kpa"));
}

TEST_F(GyrocompCliTest, DryRunShowsTheSpecFromTheFileAndTheFlagsInApiUnits) {
  const std::string path = WriteSpec(TinySpec());
  const Outcome r =
      Gyrocomp({"submit", "--spec", path, "--pressure", "0.6MPa", "--speed", "0.5Hz", "--viscosity",
                "1Pa.s", "--angle", "0.5deg", "--gyrations", "2", "--dry-run"},
               false);
  ASSERT_EQ(r.code, kOk) << r;
  const v1::JobSpec spec = ParseJson<v1::JobSpec>(r.out);
  const v1::GyratoryScene& g = spec.gyratory();
  EXPECT_DOUBLE_EQ(g.pressure_kpa(), 600);
  EXPECT_DOUBLE_EQ(g.speed_rpm(), 30);
  EXPECT_DOUBLE_EQ(g.viscosity_cp(), 1000);
  EXPECT_DOUBLE_EQ(g.tilt_deg(), 0.5);
  EXPECT_DOUBLE_EQ(g.gyrations(), 2);
  EXPECT_EQ(g.duration(), 0);          // replaced by --gyrations
  EXPECT_EQ(g.particle_count(), 150);  // from the file
  // The flags alone make TinySpec.
  const Outcome flags = Gyrocomp(Concat({"submit", "--dry-run"}, kTinyFlags), false);
  ASSERT_EQ(flags.code, kOk) << flags;
  v1::JobSpec expected = TinySpec();
  expected.mutable_gyratory()->clear_settle_energy_ratio();
  expected.mutable_gyratory()->clear_settle_max_time();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(ParseJson<v1::JobSpec>(flags.out),
                                                                 expected))
      << flags.out;
}

TEST_F(GyrocompCliTest, NoDaemonOnTheAddressIsUnavailable) {
  const std::string closed = "127.0.0.1:" + std::to_string(ClosedPort());
  for (const std::vector<std::string>& args : {std::vector<std::string>{"list"},
                                               {"server-info"},
                                               {"watch", "abc"},
                                               {"show", "abc"},
                                               Concat({"submit"}, kTinyFlags)}) {
    const Outcome r = Gyrocomp(Concat({"--address", closed}, args), false);
    EXPECT_EQ(r.code, kUnavailable) << args[0] << r;
    EXPECT_THAT(r.err,
                AllOf(StartsWith("gyrocomp: error: "), HasSubstr("UNAVAILABLE"), HasSubstr(closed)))
        << args[0];
  }
  // GYROCOMP_ADDRESS is the default address.
  ::setenv("GYROCOMP_ADDRESS", closed.c_str(), 1);
  const Outcome from_env = Gyrocomp({"list"}, false);
  ::unsetenv("GYROCOMP_ADDRESS");
  EXPECT_EQ(from_env.code, kUnavailable);
  EXPECT_THAT(from_env.err, HasSubstr(closed));
}

TEST_F(GyrocompCliTest, UnknownIdsAreNotFoundAndABadSpecIsRefusedNamingTheField) {
  options_.runner.workers = 0;  // nothing runs
  Start();
  for (const std::vector<std::string>& args : {std::vector<std::string>{"show", "nope"},
                                               {"watch", "nope"},
                                               {"result", "nope"},
                                               {"fit", "nope"},
                                               {"cancel", "nope"},
                                               {"delete", "nope"},
                                               {"sweep", "show", "nope"}}) {
    const Outcome r = Gyrocomp(args);
    EXPECT_EQ(r.code, kNotFound) << args[0] << r;
    EXPECT_THAT(r.err, AllOf(StartsWith("gyrocomp: error: "), HasSubstr("NOT_FOUND")));
  }
  const Outcome bad = Gyrocomp({"submit", "--pressure", "0kPa", "--duration", "1s"});
  EXPECT_EQ(bad.code, kRefused) << bad;
  EXPECT_THAT(bad.err, AllOf(HasSubstr("INVALID_ARGUMENT"), HasSubstr("gyratory.pressure_kpa")));
  // A queued job has no result yet (FAILED_PRECONDITION); delete needs a finished one.
  const Outcome queued = Gyrocomp(Concat({"--quiet", "submit"}, kTinyFlags));
  ASSERT_EQ(queued.code, kOk) << queued;
  const std::string id = queued.out.substr(0, queued.out.find('\n'));
  EXPECT_EQ(Gyrocomp({"result", id}).code, kRefused);
  EXPECT_EQ(Gyrocomp({"delete", id}).code, kRefused);
  const Outcome cancel = Gyrocomp({"cancel", id});
  EXPECT_EQ(cancel.code, kOk) << cancel;
  EXPECT_THAT(cancel.out, HasSubstr("CANCELLED"));
  EXPECT_EQ(Gyrocomp({"watch", id}).code, kJobCancelled);
  EXPECT_EQ(Gyrocomp({"delete", id}).code, kOk);
}

TEST_F(GyrocompCliTest, AVeryLongIdIsNotFoundNotAMetadataError) {
  // The daemon once echoed the whole id, which overflowed gRPC's 8 KiB
  // metadata limit: RESOURCE_EXHAUSTED, exit 5.
  options_.runner.workers = 0;
  Start();
  const std::string id(10000, 'x');
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"show", id}, {"cancel", id}, {"result", id}}) {
    const Outcome r = Gyrocomp(args);
    EXPECT_EQ(r.code, kNotFound) << args[0] << r;
    EXPECT_THAT(r.err, AllOf(HasSubstr("NOT_FOUND"), HasSubstr("(10000 characters)")));
  }
}

TEST_F(GyrocompCliTest, SubmitWatchesToTheEndAndEveryOutputReadsBackAsGetResult) {
  Start();
  const std::string id_file = (dir_ / "job_id").string();
  const Outcome submit =
      Gyrocomp(Concat({"--quiet", "submit", "--watch", "--id-file", id_file}, kTinyFlags));
  ASSERT_EQ(submit.code, kOk) << submit;
  const std::string id = submit.out.substr(0, submit.out.find('\n'));
  EXPECT_EQ(submit.out, id + "\n");  // --quiet: the id only
  std::string id_from_file;
  std::ifstream(id_file) >> id_from_file;
  EXPECT_EQ(id_from_file, id);
  const v1::JobResult direct = GetResult(id);
  ASSERT_EQ(direct.gyratory().status(), v1::GyratoryResult::SUCCEEDED);

  // The curve CSV: one header row with units, then every sample, exactly.
  const Outcome csv = Gyrocomp({"result", id, "--csv"});
  ASSERT_EQ(csv.code, kOk) << csv;
  const auto rows = ParseCsv(csv.out);
  ASSERT_EQ(static_cast<int>(rows.size()), direct.gyratory().samples_size() + 1);
  EXPECT_THAT(rows[0], ::testing::ElementsAre("t_s", "t_hat", "t_tilde", "gyrations", "height_mm",
                                              "solid_fraction", "visco_plastic_solid_fraction",
                                              "pressure_kpa", "pressure_rms_kpa", "coordination",
                                              "kinetic_energy_j", "max_overlap_ratio",
                                              "core_solid_fraction"));
  for (int i = 0; i < direct.gyratory().samples_size(); ++i) {
    const v1::CompactionSample& s = direct.gyratory().samples(i);
    const auto& row = rows[static_cast<std::size_t>(i) + 1];
    ASSERT_EQ(row.size(), 13u);
    EXPECT_EQ(Number(row[0]), s.t());
    EXPECT_EQ(Number(row[3]), s.gyrations());
    EXPECT_DOUBLE_EQ(Number(row[4]), s.height() * 1e3);
    EXPECT_EQ(Number(row[5]), s.solid_fraction());
    EXPECT_EQ(Number(row[6]), s.visco_plastic_solid_fraction());
    EXPECT_DOUBLE_EQ(Number(row[7]), s.pressure() * 1e-3);
    EXPECT_EQ(Number(row[9]), s.coordination());
  }
  const Outcome gyrations = Gyrocomp({"result", id, "--gyrations"});
  EXPECT_EQ(gyrations.code, kOk);
  EXPECT_EQ(static_cast<int>(ParseCsv(gyrations.out).size()),
            direct.gyratory().gyrations_size() + 1);
  const Outcome histograms = Gyrocomp({"result", id, "--histograms"});
  EXPECT_EQ(histograms.code, kOk);
  EXPECT_THAT(histograms.out,
              StartsWith("t_s,bin,f_over_mean_low,f_over_mean_high,density,count\n"));

  // --json is the whole JobResult.
  const Outcome json = Gyrocomp({"result", id, "--json"});
  ASSERT_EQ(json.code, kOk);
  EXPECT_TRUE(SameMessage(ParseJson<v1::JobResult>(json.out), direct));

  const Outcome summary = Gyrocomp({"result", id});
  EXPECT_EQ(summary.code, kOk);
  EXPECT_THAT(summary.out, AllOf(HasSubstr("SUCCEEDED"), HasSubstr("final: t = 0.02 s"),
                                 HasSubstr("time scales:"), HasSubstr("load_and_gyrate"),
                                 HasSubstr("ns/particle-step")));
  const Outcome fit = Gyrocomp({"fit", id});
  EXPECT_EQ(fit.code, kOk) << fit;
  EXPECT_THAT(fit.out, AllOf(HasSubstr("LAW"), HasSubstr("R^2"), HasSubstr("AIC"),
                             HasSubstr("mehta"), HasSubstr("log_linear")));
  const Outcome fit_json = Gyrocomp({"fit", id, "--json"});
  EXPECT_TRUE(SameMessage(ParseJson<v1::CompactionFits>(fit_json.out), direct.gyratory().fits()));

  // watch of a finished job: the final state at once.
  const Outcome watch = Gyrocomp({"watch", id});
  EXPECT_EQ(watch.code, kOk) << watch;
  EXPECT_THAT(watch.out, HasSubstr("SUCCEEDED"));

  const Outcome show = Gyrocomp({"show", id});
  EXPECT_EQ(show.code, kOk);
  EXPECT_THAT(show.out,
              AllOf(HasSubstr(id), HasSubstr("SUCCEEDED"), HasSubstr("10 kPa at 100 rpm")));
  EXPECT_EQ(ParseJson<v1::Job>(Gyrocomp({"show", id, "--json"}).out).id(), id);

  const Outcome list = Gyrocomp({"list"});
  EXPECT_EQ(list.code, kOk);
  EXPECT_THAT(list.out, AllOf(HasSubstr("ID"), HasSubstr(id), HasSubstr("N=150 10kPa 100rpm 0cP")));
  EXPECT_THAT(Gyrocomp({"list", "--state", "succeeded"}).out, HasSubstr(id));
  EXPECT_THAT(Gyrocomp({"list", "--state", "running"}).out, Not(HasSubstr(id)));
  EXPECT_EQ(ParseJson<v1::ListJobsResponse>(Gyrocomp({"list", "--json"}).out).jobs_size(), 1);

  const Outcome info = Gyrocomp({"server-info"});
  EXPECT_EQ(info.code, kOk);
  EXPECT_THAT(info.out,
              AllOf(HasSubstr("gyrocompd"), HasSubstr("workers     2"), HasSubstr("1 succeeded")));
  const v1::ServerInfo parsed = ParseJson<v1::ServerInfo>(Gyrocomp({"server-info", "--json"}).out);
  EXPECT_EQ(parsed.workers(), 2);
  EXPECT_EQ(parsed.job_counts().succeeded(), 1);

  EXPECT_EQ(Gyrocomp({"delete", id}).code, kOk);
  EXPECT_EQ(Gyrocomp({"show", id}).code, kNotFound);
}

TEST_F(GyrocompCliTest, AJobAGuardStopsExitsWithJobFailedAndItsReason) {
  Start();
  v1::JobSpec spec = TinySpec();
  spec.mutable_gyratory()->mutable_guards()->set_kinetic_energy_limit(1e-12);
  const Outcome r = Gyrocomp({"submit", "--spec", WriteSpec(spec), "--watch"});
  EXPECT_EQ(r.code, kJobFailed) << r;
  EXPECT_THAT(r.err, AllOf(StartsWith("gyrocomp: error: job "), HasSubstr("FAILED")));
  const std::string id = r.out.substr(r.out.find("job ") + 4, 32);
  const Outcome csv = Gyrocomp({"result", id, "--csv"});
  EXPECT_EQ(csv.code, kJobFailed) << csv;
  EXPECT_EQ(csv.out, "");  // no CSV that could pass for a curve
  EXPECT_EQ(Gyrocomp({"result", id}).code, kJobFailed);
  EXPECT_EQ(Gyrocomp({"watch", id}).code, kJobFailed);
  EXPECT_THAT(Gyrocomp({"list", "--state", "failed"}).out, HasSubstr(id));
}

TEST_F(GyrocompCliTest, CancellingAWatchedJobEndsTheWatchWithJobCancelled) {
  options_.runner.workers = 1;
  Start();
  const v1::Job job = Submit(TinySpec(1.0));
  auto watch = Spawn({"watch", job.id()});
  WaitFor(job.id(), [](const v1::Job& j) { return j.state() == v1::Job::RUNNING; });
  const Outcome cancel = Gyrocomp({"cancel", job.id()});
  EXPECT_EQ(cancel.code, kOk) << cancel;
  EXPECT_EQ(watch->Wait(), kJobCancelled) << watch->Err();
  EXPECT_THAT(watch->Err(), HasSubstr("CANCELLED"));
}

TEST_F(GyrocompCliTest, WatchResumesAfterTheDaemonRestartsAndMissesNoSample) {
  options_.runner.workers = 1;
  Start();
  // About 4 s of stage IV here, 601 samples. The watch stream holds the
  // daemon's shutdown for its 1 s of grace, and the job runs on meanwhile:
  // it must outlast that by far (0.3 s of simulated time did not once the
  // engine got faster), so that the restart lands well before the end.
  const v1::Job job = Submit(TinySpec(1.2, 0.002));
  auto watch = Spawn({"watch", job.id(), "--json", "--reconnect-timeout", "30"});
  WaitFor(job.id(), [](const v1::Job& j) { return j.progress().samples() >= 20; });
  const int port = daemon_->port();
  StopDaemon();  // graceful: the job checkpoints and goes back to the queue
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  options_.listen = "127.0.0.1:" + std::to_string(port);
  StartDaemon();
  ASSERT_EQ(daemon_->port(), port);
  EXPECT_EQ(watch->Wait(), kOk) << watch->Err();
  EXPECT_THAT(watch->Err(), AllOf(HasSubstr("connection lost"), HasSubstr("reconnected")));

  // One JSON event per line; every sample index once, in order.
  std::vector<std::int64_t> indices;
  std::istringstream lines(watch->Out());
  std::string line;
  bool final_seen = false;
  while (std::getline(lines, line)) {
    const v1::JobEvent event = ParseJson<v1::JobEvent>(line);
    if (event.has_sample()) indices.push_back(event.sample().index());
    if (event.has_state_change() && event.state_change().state() == v1::Job::SUCCEEDED) {
      final_seen = true;
    }
  }
  EXPECT_TRUE(final_seen);
  const v1::JobResult result = GetResult(job.id());
  ASSERT_EQ(static_cast<int>(indices.size()), result.gyratory().samples_size());
  for (std::size_t i = 0; i < indices.size(); ++i) {
    ASSERT_EQ(indices[i], static_cast<std::int64_t>(i));
  }
}

TEST_F(GyrocompCliTest, ASweepRunsEveryPointAndShowsThem) {
  Start();
  const std::string base = WriteSpec(TinySpec(0.01));
  const Outcome sweep = Gyrocomp({"--quiet", "sweep", "--spec", base, "--pressure", "10kPa,20kPa",
                                  "--watch", "--poll", "0.2"});
  ASSERT_EQ(sweep.code, kOk) << sweep;
  const std::string id = sweep.out.substr(0, sweep.out.find('\n'));
  const Outcome show = Gyrocomp({"sweep", "status", id});
  EXPECT_EQ(show.code, kOk) << show;
  EXPECT_THAT(show.out, AllOf(HasSubstr("2/2 done (2 succeeded"), HasSubstr("PRESSURE [kPa]")));
  const v1::Sweep parsed = ParseJson<v1::Sweep>(Gyrocomp({"sweep", "show", id, "--json"}).out);
  ASSERT_EQ(parsed.job_ids_size(), 2);
  EXPECT_THAT(show.out, AllOf(HasSubstr(parsed.job_ids(0)), HasSubstr(parsed.job_ids(1))));
  EXPECT_THAT(Gyrocomp({"sweep", "list"}).out, HasSubstr(id));
  EXPECT_THAT(Gyrocomp({"list", "--sweep", id}).out,
              AllOf(HasSubstr(parsed.job_ids(0)), HasSubstr("20kPa")));
  EXPECT_EQ(Gyrocomp({"sweep", "cancel", id}).code, kOk);
  const Outcome bad = Gyrocomp({"sweep", "--spec", base, "--pressure", "10kPa,20"});
  EXPECT_EQ(bad.code, kUsage);
  EXPECT_THAT(bad.err, HasSubstr("--pressure '20'"));
}

TEST_F(GyrocompCliTest, SweepSeedsAreTheInnermostAxisAndMustBeWholeNumbers) {
  const std::string base = WriteSpec(TinySpec(0.01));
  const Outcome dry = Gyrocomp({"sweep", "--spec", base, "--seeds", "4,5,6", "--dry-run"}, false);
  ASSERT_EQ(dry.code, kOk) << dry;
  const v1::SweepSpec spec = ParseJson<v1::SweepSpec>(dry.out);
  ASSERT_EQ(spec.seeds_size(), 3);
  EXPECT_EQ(spec.seeds(2), 6u);
  for (const char* bad : {"1,,2", "-1", "1.5", "x"}) {
    const Outcome refused = Gyrocomp({"sweep", "--spec", base, "--seeds", bad, "--dry-run"}, false);
    EXPECT_EQ(refused.code, kUsage) << bad;
    EXPECT_THAT(refused.err, HasSubstr("is not a seed")) << bad;
  }
}

TEST_F(GyrocompCliTest, TlsAndTheBearerTokenAreSentAsTheDaemonRequires) {
  if (std::system("openssl version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no openssl";
  const std::string command =
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 "
      "-subj /CN=localhost -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout '" +
      (dir_ / "key.pem").string() + "' -out '" + (dir_ / "cert.pem").string() +
      "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  options_.runner.workers = 0;
  options_.security = {(dir_ / "cert.pem").string(), (dir_ / "key.pem").string(), "s3cret"};
  daemon_ = std::make_unique<Daemon>(options_);
  daemon_->Start();
  address_ = "localhost:" + std::to_string(daemon_->port());
  const std::string ca = (dir_ / "cert.pem").string();

  const Outcome with_token = Gyrocomp({"--tls-ca", ca, "--token", "s3cret", "server-info"});
  EXPECT_EQ(with_token.code, kOk) << with_token;
  const Outcome without = Gyrocomp({"--tls-ca", ca, "server-info"});
  EXPECT_EQ(without.code, kRefused) << without;
  EXPECT_THAT(without.err, HasSubstr("UNAUTHENTICATED"));
  ::setenv("GYROCOMP_TOKEN", "s3cret", 1);
  const Outcome from_env = Gyrocomp({"--tls-ca", ca, "list"});
  ::unsetenv("GYROCOMP_TOKEN");
  EXPECT_EQ(from_env.code, kOk) << from_env;
  const Outcome plaintext = Gyrocomp({"--token", "s3cret", "--timeout", "5", "server-info"});
  EXPECT_EQ(plaintext.code, kUnavailable) << plaintext;
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
