// The gyratory compactor's run (internal to scenes/): the four stages of
// docs/physics.md section 4 on one engine, their samples, histograms and
// snapshots, and the checkpoint that resumes them. gyratory_scene.cc's
// RunGyratory drives it; compactor_stages.cc holds the stages,
// compactor_output.cc what they record, compactor_checkpoint.cc the state.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/core_region.h"
#include "gyrocomp/core/gradation.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/insertion.h"
#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/random.h"
#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/timestep.h"

namespace gyrocomp::core::compactor {

inline constexpr double kGravity = 9.81;
// Loose enough that random sequential addition always succeeds.
inline constexpr double kFillSolidFraction = 0.3;  // random sequential addition jams near 0.38
// Solid fraction assumed when a target height sets the particle count.
inline constexpr double kExpectedSolidFraction = 0.6;

// Mean sphere volume for diameters uniform in [a, b]: (pi / 6) E[d^3].
inline double MeanVolume(const GyratorySpec& s) {
  if (s.gradation) return SimulatedSizes(*s.gradation).mean_volume;
  const double a = (1.0 - s.size_spread) * s.mean_diameter;
  const double b = (1.0 + s.size_spread) * s.mean_diameter;
  const double mean_cube = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  return std::numbers::pi / 6.0 * mean_cube;
}

// A graded fill's radii, drawn from the seed's stream, largest first.
inline std::vector<double> GradedRadii(int n, const SizeDistribution& sizes, Random& rng) {
  std::vector<double> radii(static_cast<std::size_t>(n));
  for (double& r : radii) r = 0.5 * DrawDiameter(sizes, rng);
  std::sort(radii.begin(), radii.end(), std::greater<>());
  return radii;
}

inline std::string Format(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

using Clock = std::chrono::steady_clock;
inline double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The running experiment: the engine plus the handles of its walls.
class Compactor {
 public:
  Compactor(const GyratorySpec& spec, const GyratoryHooks& hooks, GyratoryResult& result)
      : spec_(spec), hooks_(hooks), result_(result) {}

  void Run(const std::string* resume_from);

 private:
  bool Fill();
  bool Settle();
  bool Tilt();
  // False (with the failure set) if a hand-set time step cannot resolve the loaded contacts.
  bool StartLoading();
  // A guard trip if spec_.time_step exceeds kMaxTimeStepOverAutomatic x the automatic step.
  std::optional<GuardTrip> UnresolvedTimeStep(const TimeStepLimits& automatic,
                                              const char* what) const;
  TimeStepInputs LoadingTimeStepInputs() const;
  void Gyrate();
  double SampleInterval() const;
  double FirstSampleTime() const;
  double NextSampleTime(double scheduled) const;
  TimeStepLimits LoadingTimeStep() const;
  CompactionSample Sample(double t);
  double CoreSolidFraction() const;
  void AddGyrationRow(int k, double t);
  void Histogram(double t);
  // Hands a snapshot to the hook, if there is one.
  void TakeSnapshot(const char* stage, double time, double scheduled, int index);
  // The stage IV snapshots due at t (within half a step).
  void TakeDueSnapshots(double t);
  std::string SaveCheckpoint() const;
  void RestoreCheckpoint(const std::string& bytes);

  double Height() const { return sim_->walls()[top_].point.z - sim_->walls()[bottom_].point.z; }
  double SolidFraction(double height, double tilt) const {
    return SpecimenSolidFraction(solids_volume_, 2.0 * radius_, height, tilt);
  }
  double PackingTop() const {
    const Particles& p = sim_->Whole().particles();
    double top = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.position[i].z + p.radius[i]);
    return top;
  }
  double KineticEnergy() const { return MeasureEnergies(sim_->Whole()).kinetic(); }
  bool Cancelled() const { return hooks_.cancelled && hooks_.cancelled(); }
  bool Fail(const GuardTrip& trip) {
    result_.failure = trip;
    return false;
  }
  void Report(const char* name, double end_time, double phi, const std::string& note,
              Clock::time_point started) {
    if (muted_) return;
    if (spec_.snapshot_stages && std::string(name) != "load_and_gyrate") {
      TakeSnapshot(name, sim_->time(), sim_->time(), next_stage_snapshot_++);
    }
    StageReport r{name, end_time, phi, KineticEnergy(), Since(started), note};
    result_.stages.push_back(r);
    if (hooks_.on_stage) hooks_.on_stage(r);
  }
  // Runs to `end` in chunks, polling cancellation; false on a guard trip or cancel.
  bool RunChunked(double end);
  std::optional<GuardTrip> ContainmentCheck() const;

  const GyratorySpec& spec_;
  const GyratoryHooks& hooks_;
  GyratoryResult& result_;
  std::unique_ptr<Simulation> sim_;
  std::size_t bottom_ = 0, top_ = 0, mold_ = 0;
  double radius_ = 0.0;         // mold radius
  double solids_volume_ = 0.0;  // sum of sphere volumes
  double specimen_mass_ = 0.0;
  double fill_height_ = 0.0;
  LubricationParams fluid_;
  bool cancelled_ = false;
  bool muted_ = false;  // while re-creating the scene to resume: no stage reports
  Clock::time_point run_started_;
  const char* stage_ = "fill";  // for progress reports in stages I-III
  // Snapshots: the stage IV schedule, the next one due, and how many stage
  // snapshots come before them (their indices follow).
  std::vector<double> snapshot_times_;
  std::size_t next_snapshot_ = 0;
  int next_stage_snapshot_ = 0;
  TimeStepInputs step_inputs_;  // of the preparation, with the fluid

  // Stage IV bookkeeping, all of it in the checkpoint.
  struct LoopState {
    double t0 = 0.0;           // engine time at the start of loading
    double next_sample = 0.0;  // stage IV time of the next sample
    double pressure_sum = 0.0, pressure_sq = 0.0, pressure_n = 0.0;
    int last_gyration = 0;
    std::size_t next_histogram = 0;
    double wall_seconds_before = 0.0;  // wall time of the runs before a resume
  } loop_;
};

}  // namespace gyrocomp::core::compactor
