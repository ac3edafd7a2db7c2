// What gyrocomp-sim makes of a gyratory run besides the result JSON and
// its CSV tables (proto/io/result_csv.h): the live progress lines and the
// closing summary. Kept out of main so that tests can use them.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::server {

// The CSV tables are proto/io/result_csv.h's (shared with the CLI).

// How far stage IV is towards its stop criterion, in [0, 1]: the largest
// fraction over the criteria that are set (the run stops at the first one
// reached). The solid-fraction criterion counts from `initial_solid_fraction`.
double FractionDone(const core::GyratorySpec& spec, const core::CompactionSample& sample,
                    double initial_solid_fraction);

// Live progress for a person: a line at the end of each stage, and a
// sample line (t, gyrations, phi, plate pressure, percent done) at most once
// per `interval` seconds of the injected wall clock, so a fast run does not
// flood the terminal.
class ProgressPrinter {
 public:
  using Clock = std::function<double()>;  // wall seconds, monotonic

  ProgressPrinter(const core::GyratorySpec& spec, std::ostream& out, Clock clock,
                  double interval = 1.0);

  void OnStage(const core::StageReport& stage);
  void OnSample(const core::CompactionSample& sample);
  // Stages II-III have no samples: a line about once per interval with the clock.
  void OnProgress(const std::string& stage, double engine_time);

  // Hooks that call the two above; this printer must outlive the run.
  core::GyratoryHooks Hooks();

 private:
  const core::GyratorySpec& spec_;
  std::ostream& out_;
  Clock clock_;
  double interval_;
  double last_print_;
  bool have_initial_ = false;
  double initial_solid_fraction_ = 0.0;
};

// A steady_clock reading in seconds, for ProgressPrinter.
double WallSeconds();

// The closing summary: stop reason and final phi, the four fits (name,
// R^2, converged), the best law, the time scales and the elastic correction.
std::string Summary(const v1::GyratoryResult& result);

}  // namespace gyrocomp::server
