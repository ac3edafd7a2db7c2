#include "progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "format.h"

namespace gyrocomp::cli {
namespace {

constexpr int kBarWidth = 24;
constexpr double kRedrawInterval = 0.1;  // s between terminal redraws

}  // namespace

bool StdoutIsTerminal() { return ::isatty(STDOUT_FILENO) == 1; }

ProgressBar::ProgressBar(std::ostream& out, bool terminal, std::function<double()> wall_seconds,
                         double log_step)
    : out_(out), terminal_(terminal), wall_seconds_(std::move(wall_seconds)), log_step_(log_step) {}

double ProgressBar::Eta(double fraction_done) const {
  const double elapsed = now_ - start_wall_;
  const double done = fraction_done - start_fraction_;
  if (elapsed < 0.5 || done < 1e-3) return -1;
  return std::max(0.0, (1 - fraction_done) * elapsed / done);
}

std::string ProgressBar::Line(const ProgressView& view) const {
  const double f = std::clamp(view.fraction_done, 0.0, 1.0);
  const int filled = static_cast<int>(std::lround(f * kBarWidth));
  const double eta = Eta(f);
  char percent[16];
  std::snprintf(percent, sizeof percent, "%3.0f%%", 100 * f);
  return "[" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(kBarWidth - filled), '.') + "] " + percent +
         "  phi " + Fixed(view.solid_fraction, 4) +
         (std::isfinite(view.core_solid_fraction)
              ? " (core " + Fixed(view.core_solid_fraction, 4) + ")"
              : "") +
         "  gyr " + Fixed(view.gyrations, 2) + "  t " +
         General(view.t, 4) + " s  ETA " + (eta < 0 ? "--" : FormatDuration(eta));
}

void ProgressBar::Update(const ProgressView& view) {
  now_ = wall_seconds_();
  if (!started_) {
    started_ = true;
    start_wall_ = now_;
    start_fraction_ = view.fraction_done;
  }
  last_ = view;
  const bool complete = view.fraction_done >= 1;
  if (terminal_) {
    if (!complete && last_draw_ >= 0 && now_ - last_draw_ < kRedrawInterval) return;
    last_draw_ = now_;
    out_ << "\r\033[K" << Line(view) << std::flush;
    drawn_ = true;
    return;
  }
  const long step = static_cast<long>(std::floor(view.fraction_done / log_step_ + 1e-9));
  if (step <= last_logged_step_) return;
  last_logged_step_ = step;
  out_ << Line(view) << "\n" << std::flush;
}

void ProgressBar::Note(const std::string& line) {
  if (terminal_ && drawn_) out_ << "\r\033[K";
  out_ << line << "\n";
  if (terminal_ && drawn_) out_ << Line(last_);
  out_ << std::flush;
}

void ProgressBar::Finish() {
  if (terminal_ && drawn_) {
    out_ << "\r\033[K" << Line(last_) << "\n" << std::flush;
    drawn_ = false;
  }
}

}  // namespace gyrocomp::cli
