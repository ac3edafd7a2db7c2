// Jobs with ranks 2 through the real daemon in-process, its local pool
// launching real `mpirun -np 2 gyrocomp-worker` (GYROCOMP_WORKER_PATH) over
// its unix socket: the result is the bits of ranks 1 (every rank computes
// the same result, whether the engine splits the scene or each rank runs it
// whole); a cancel stops every rank; kill -9 of one rank ends the attempt
// (mpirun ends the others) and the job resumes from its last checkpoint to
// the same bits; a daemon shutdown mid-run hands the job back checkpointed.
// Free scenes too: their stored result and snapshots on 2 ranks are the
// bytes of 1 rank's (but for the wall times), and a cancel stops every rank.
// Registered only when the build has MPI (tests/server/daemon/CMakeLists.txt).
#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The gyrocomp-worker processes running under the daemon whose socket is
// in `dir`, by MPI rank (OMPI_COMM_WORLD_RANK in their environment).
std::map<int, pid_t> WorkerRanks(const std::filesystem::path& dir) {
  std::map<int, pid_t> ranks;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string command = ReadText(entry.path() / "cmdline");
    if (command.find("gyrocomp-worker") == std::string::npos ||
        command.find(dir.string()) == std::string::npos || command.rfind("mpirun", 0) == 0) {
      continue;
    }
    const std::string environment = ReadText(entry.path() / "environ");
    const std::string key = std::string("OMPI_COMM_WORLD_RANK=");
    const std::size_t at = environment.find(key);
    if (at == std::string::npos) continue;
    ranks[std::atoi(environment.c_str() + at + key.size())] = std::stoi(name);
  }
  return ranks;
}

// No process of this daemon's mpirun jobs is left (mpirun or a rank).
bool NoneLeft(const std::filesystem::path& dir, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    bool any = false;
    for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      const std::string command = ReadText(entry.path() / "cmdline");
      const std::string status = ReadText(entry.path() / "status");
      if (command.find(dir.string()) != std::string::npos &&
          status.find("State:\tZ") == std::string::npos) {
        any = true;
      }
    }
    if (!any) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

class MpiRanksTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.runner.workers = 1;
    options_.limits.spec.max_ranks_per_job = 2;
    options_.mpi.worker_path = GYROCOMP_WORKER_PATH;
    options_.runner.checkpoint_interval_s = 0.2;
  }

  // The rest of the result that is the run's alone (not its wall times):
  // stop reason, histograms, time scales, elastic correction and fits.
  std::string Summary(const std::string& job_id) {
    const v1::JobResult result = Result(job_id);
    const v1::GyratoryResult& g = result.gyratory();
    std::string out = g.stop_reason();
    for (const auto& histogram : g.histograms()) out += histogram.SerializeAsString();
    out += g.time_scales().SerializeAsString() + g.elastic().SerializeAsString() +
           g.fits().SerializeAsString();
    return out;
  }

  std::string MpiLog(const std::string& job_id) {
    return ReadText(dir_ / "mpi" / (job_id + ".log"));
  }

  static v1::JobSpec TwoRanks(v1::JobSpec spec) {
    spec.set_ranks(2);
    return spec;
  }

  // The stored result of a free scene, serialized, its wall times (the
  // run's clock, not its physics) zeroed.
  std::string FreeResult(const std::string& job_id) {
    v1::JobResult result = Result(job_id);
    EXPECT_TRUE(result.has_free_scene());
    v1::RunStatistics* statistics = result.mutable_free_scene()->mutable_statistics();
    statistics->clear_wall_seconds();
    statistics->clear_ns_per_particle_step();
    return result.SerializeAsString();
  }
};

v1::Vec3 Vec(double x, double y, double z) {
  v1::Vec3 v;
  v.set_x(x);
  v.set_y(y);
  v.set_z(z);
  return v;
}

// 80 soft spheres falling in a 10 x 10 x 20 mm box under gravity, a servo
// lid pressing down (tests/core/scene_fixtures.h's SettlingBox): the
// engine cuts the box into slabs along z, one a rank.
v1::JobSpec FreeSettlingBox(double duration) {
  v1::JobSpec spec;
  v1::FreeScene* f = spec.mutable_free_scene();
  v1::Material* soft = f->add_materials();
  soft->set_name("soft");
  soft->set_youngs_modulus(1e8);
  soft->set_poisson_ratio(0.25);
  soft->set_density(2650);
  soft->set_friction(0.3);
  soft->set_restitution(0.5);
  v1::RandomFill* fill = f->mutable_random_fill();
  fill->set_count(80);
  fill->set_radius_min(0.8e-3);
  fill->set_radius_max(1.2e-3);
  *fill->mutable_box_min() = Vec(0, 0, 0);
  *fill->mutable_box_max() = Vec(0.01, 0.01, 0.02);
  const double L = 0.01;
  for (const auto& [point, normal] : std::vector<std::pair<v1::Vec3, v1::Vec3>>{
           {Vec(0, 0, 0), Vec(0, 0, 1)},
           {Vec(0, 0, 0), Vec(1, 0, 0)},
           {Vec(L, 0, 0), Vec(-1, 0, 0)},
           {Vec(0, 0, 0), Vec(0, 1, 0)},
           {Vec(0, L, 0), Vec(0, -1, 0)}}) {
    v1::Plane* plane = f->add_planes();
    *plane->mutable_point() = point;
    *plane->mutable_normal() = normal;
  }
  v1::Plane* lid = f->add_planes();
  *lid->mutable_point() = Vec(0, 0, 0.021);
  *lid->mutable_normal() = Vec(0, 0, -1);
  lid->set_target_pressure(500);
  lid->set_area(L * L);
  lid->set_mass(0.01);
  *f->mutable_gravity() = Vec(0, 0, -9.81);
  f->set_duration(duration);
  f->set_seed(3);
  for (const int id : {0, 5, 40}) f->mutable_output()->add_trajectory_particles(id);
  f->mutable_output()->set_trajectory_interval(0.005);
  f->mutable_output()->set_final_state(true);
  f->mutable_output()->add_snapshot_times(0.004);
  f->mutable_output()->set_snapshot_interval(0.01);
  return spec;
}

// Two spheres meeting head-on along z, 6 mm apart at the start: in
// different slabs, so on different ranks until they meet.
v1::JobSpec FreeHeadOnImpact() {
  v1::JobSpec spec;
  v1::FreeScene* f = spec.mutable_free_scene();
  f->add_materials();
  for (const double side : {-1.0, 1.0}) {
    v1::Particle* p = f->add_particles();
    p->set_radius(1e-3);
    *p->mutable_position() = Vec(0, 0, 4e-3 * side);
    *p->mutable_velocity() = Vec(0, 0, -1.0 * side);
  }
  f->set_duration(4e-3);
  f->mutable_output()->add_trajectory_particles(0);
  f->mutable_output()->add_trajectory_particles(1);
  f->mutable_output()->set_trajectory_interval(1e-3);
  f->mutable_output()->set_final_state(true);
  f->mutable_output()->add_snapshot_times(3e-3);  // about when they touch
  return spec;
}

TEST_F(MpiRanksTest, TwoRanksThroughMpirunGiveTheBitsOfOne) {
  StartDaemon();
  const v1::JobSpec spec = TinySpec(0.03, 0.002);
  const std::string one = Submit(spec).id();
  ASSERT_EQ(WaitFor(one, Finished, 60).state(), v1::Job::SUCCEEDED);
  const std::string two = Submit(TwoRanks(spec)).id();
  const v1::Job done = WaitFor(two, Finished, 120);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason() << "\n" << MpiLog(two);
  EXPECT_EQ(done.effective_spec().ranks(), 2);
  EXPECT_EQ(Curve(two), Curve(one));
  EXPECT_EQ(Summary(two), Summary(one));
  EXPECT_FALSE(Curve(two).empty());
  EXPECT_TRUE(NoneLeft(dir_, 10));
}

TEST_F(MpiRanksTest, ACancelStopsEveryRank) {
  StartDaemon();
  const std::string id = Submit(TwoRanks(TinySpec(5, 0.002))).id();
  const v1::Job running = WaitFor(
      id, [](const v1::Job& j) { return j.progress().samples() > 3; }, 60);
  EXPECT_THAT(
      running.placement(),
      ::testing::MatchesRegex("gyrocompd's local pool \\(mpirun -np 2\\), rank 0 .*:[0-9]+"));
  EXPECT_EQ(WorkerRanks(dir_).size(), 2u);
  v1::CancelJobRequest request;
  request.set_job_id(id);
  v1::Job job;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelJob(&context, request, &job).ok());
  EXPECT_EQ(WaitFor(id, Finished, 20).state(), v1::Job::CANCELLED);
  // Both ranks stopped at the same poll and mpirun ended (no kill).
  EXPECT_TRUE(NoneLeft(dir_, 20)) << MpiLog(id);
}

// A free scene on 2 ranks through mpirun: its stored result (trajectories,
// final states, walls, contacts, energies, statistics) and snapshots are
// the bytes of 1 rank's, but for the wall times.
TEST_F(MpiRanksTest, FreeScenesOnTwoRanksGiveTheBitsOfOne) {
  StartDaemon();
  std::string two;
  for (const v1::JobSpec& spec : {FreeSettlingBox(0.03), FreeHeadOnImpact()}) {
    const std::string one = Submit(spec).id();
    ASSERT_EQ(WaitFor(one, Finished, 60).state(), v1::Job::SUCCEEDED);
    two = Submit(TwoRanks(spec)).id();
    const v1::Job done = WaitFor(two, Finished, 120);
    ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason() << "\n" << MpiLog(two);
    EXPECT_EQ(done.spec().ranks(), 2);
    EXPECT_THAT(MpiLog(two), HasSubstr("of 2 MPI ranks")) << MpiLog(two);
    EXPECT_EQ(FreeResult(two), FreeResult(one));
    const std::vector<std::string> snapshots = Snapshots(one);
    EXPECT_FALSE(snapshots.empty());
    EXPECT_EQ(Snapshots(two), snapshots);
  }
  // The impact (the last job) happened across the ranks: the spheres bounced back.
  v1::GetResultRequest request;
  request.set_job_id(two);
  v1::JobResult result;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetResult(&context, request, &result).ok());
  ASSERT_EQ(result.free_scene().final_state_size(), 2);
  EXPECT_LT(result.free_scene().final_state(0).velocity().z(), 0.0);
  EXPECT_GT(result.free_scene().final_state(1).velocity().z(), 0.0);
  EXPECT_TRUE(NoneLeft(dir_, 10));
}

// A cancel of a free scene on 2 ranks stops both at the same poll: the job
// ends CANCELLED and mpirun ends (a rank left running would hang it).
TEST_F(MpiRanksTest, ACancelStopsEveryRankOfAFreeScene) {
  // A free scene reports nothing until its end, so its worker hears of the
  // cancel from its next heartbeat (every lease_ttl_s / 3; 10 s by default).
  options_.remote.lease_ttl_s = 6;
  StartDaemon();
  v1::JobSpec spec = TwoRanks(FreeSettlingBox(20));  // minutes of steps, if not cancelled
  spec.mutable_free_scene()->mutable_output()->clear_snapshot_times();
  spec.mutable_free_scene()->mutable_output()->clear_snapshot_interval();
  const std::string id = Submit(spec).id();
  WaitFor(
      id,
      [this](const v1::Job& j) {
        return j.state() == v1::Job::RUNNING && WorkerRanks(dir_).size() == 2;
      },
      60);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the step loop
  v1::CancelJobRequest request;
  request.set_job_id(id);
  v1::Job job;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelJob(&context, request, &job).ok());
  EXPECT_EQ(WaitFor(id, Finished, 20).state(), v1::Job::CANCELLED) << MpiLog(id);
  EXPECT_TRUE(NoneLeft(dir_, 20)) << MpiLog(id);
}

// kill -9 of rank 1 mid-run: mpirun ends rank 0 too, the daemon queues the
// job again, and the pool's next mpirun resumes it from its checkpoint.
TEST_F(MpiRanksTest, KillNineOfOneRankResumesFromTheCheckpoint) {
  StartDaemon();
  const v1::JobSpec spec = TinySpec(0.1, 0.002);
  const std::string one = Submit(spec).id();
  ASSERT_EQ(WaitFor(one, Finished, 90).state(), v1::Job::SUCCEEDED);

  const std::string id = Submit(TwoRanks(spec)).id();
  // A checkpoint exists once samples are stored after the first 0.2 s of stage IV.
  WaitFor(
      id, [](const v1::Job& j) { return j.progress().samples() > 15; }, 90);
  std::map<int, pid_t> ranks = WorkerRanks(dir_);
  ASSERT_EQ(ranks.size(), 2u) << MpiLog(id);
  const pid_t victim = ranks.at(1);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  // Queued again (or already resumed): the log says why and from where.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool requeued = false;
  while (!requeued && std::chrono::steady_clock::now() < deadline) {
    std::set<pid_t> now;
    for (const auto& [rank, pid] : WorkerRanks(dir_)) now.insert(pid);
    requeued = !now.count(victim) && !now.count(ranks.at(0));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(requeued) << "the surviving rank was not ended";
  const v1::Job done = WaitFor(id, Finished, 120);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason() << "\n" << MpiLog(id);
  EXPECT_EQ(Curve(id), Curve(one));
  EXPECT_EQ(Summary(id), Summary(one));
  // The second attempt's rank 0 took the job from its checkpoint, not the start.
  EXPECT_THAT(MpiLog(id), ::testing::ContainsRegex("leased \\([^)]*\\), from sample [1-9]"))
      << MpiLog(id);
  EXPECT_TRUE(NoneLeft(dir_, 10));
}

// A shutdown mid-run (mpirun gets SIGUSR2, every rank checkpoints and the
// job is handed back) and a restart finish the job with the bits of ranks 1.
TEST_F(MpiRanksTest, AShutdownHandsTheJobBackToResume) {
  StartDaemon();
  const v1::JobSpec spec = TinySpec(0.1, 0.002);
  const std::string one = Submit(spec).id();
  ASSERT_EQ(WaitFor(one, Finished, 90).state(), v1::Job::SUCCEEDED);
  const std::vector<std::string> reference = Curve(one);
  const std::string id = Submit(TwoRanks(spec)).id();
  WaitFor(
      id, [](const v1::Job& j) { return j.progress().samples() > 10; }, 90);
  StopDaemon();
  EXPECT_TRUE(NoneLeft(dir_, 10));
  StartDaemon();
  const v1::Job done = WaitFor(id, Finished, 120);
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.failure_reason() << "\n" << MpiLog(id);
  EXPECT_EQ(Curve(id), reference);
  EXPECT_THAT(MpiLog(id), HasSubstr("handed back"));
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
