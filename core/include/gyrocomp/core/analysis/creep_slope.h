// The creep of the slow stage: the slope d phi / d ln t of the compaction
// curve over a window after the loading transient, with a standard error
// that allows for the samples' correlation (neighbouring samples of one run
// are not independent: a packing rearranges over many sample intervals).
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace gyrocomp::core::analysis {

struct CreepSlope {
  double slope = std::numeric_limits<double>::quiet_NaN();  // d phi / d ln t
  // Ordinary least squares error scaled by sqrt((1 + r) / (1 - r)), r the
  // lag-1 autocorrelation of the residuals (clamped to [0, 0.99]): the
  // effective number of independent samples of an AR(1) series.
  double standard_error = std::numeric_limits<double>::quiet_NaN();
  double residual_autocorrelation = std::numeric_limits<double>::quiet_NaN();  // r
  double window_start = 0.0;  // s
  double window_end = 0.0;    // s
  std::size_t points = 0;
  bool valid() const { return points >= 3 && slope == slope; }
};

// Fits phi = a + slope ln t over the samples with t_min <= t <= t_max and
// t > 0 and phi finite; fewer than three such samples give an invalid slope.
CreepSlope FitCreepSlope(const std::vector<double>& t, const std::vector<double>& phi,
                         double t_min,
                         double t_max = std::numeric_limits<double>::infinity());

}  // namespace gyrocomp::core::analysis
