// The progress line of `watch`: on a terminal one line redrawn in place
// ("\r"); otherwise a plain line each time another `log_step` of the run is
// done, so that a log stays readable. The ETA comes from the wall-clock rate
// seen by this process (the clock is injected, for tests).
#pragma once

#include <functional>
#include <limits>
#include <ostream>
#include <string>

namespace gyrocomp::cli {

// Whether stdout is a terminal (the bar redraws in place only there).
bool StdoutIsTerminal();

struct ProgressView {
  double fraction_done = 0;  // [0, 1]
  double solid_fraction = 0;
  double gyrations = 0;
  double t = 0;  // s of stage IV
  double core_solid_fraction = std::numeric_limits<double>::quiet_NaN();  // NaN: no core
};

class ProgressBar {
 public:
  // `wall_seconds`: a monotonic clock in seconds.
  ProgressBar(std::ostream& out, bool terminal, std::function<double()> wall_seconds,
              double log_step = 0.1);

  void Update(const ProgressView& view);
  // A line of its own (e.g. "reconnecting"): the bar is cleared first, redrawn after.
  void Note(const std::string& line);
  // Ends the bar's line (terminal) so that what follows starts on a new one.
  void Finish();

  // "[#####.....]  45%  phi 0.5651 (core 0.6096)  gyr 0.77  t 0.0046 s  ETA 12s"
  std::string Line(const ProgressView& view) const;

 private:
  double Eta(double fraction_done) const;  // s; negative: unknown

  std::ostream& out_;
  bool terminal_;
  std::function<double()> wall_seconds_;
  double log_step_;
  bool started_ = false;
  double start_wall_ = 0;
  double start_fraction_ = 0;
  double now_ = 0;
  double last_draw_ = -1;
  long last_logged_step_ = -1;
  bool drawn_ = false;  // a terminal line is on screen
  ProgressView last_{};
};

}  // namespace gyrocomp::cli
