// Contact-force statistics (Fig. 3): the distribution of normal contact
// forces f / f_mean in log-spaced bins.
#pragma once

#include <vector>

namespace gyrocomp::core {

struct ForceHistogram {
  double time = 0.0;          // s (stage IV clock)
  double mean_force = 0.0;    // f_mean, N
  int contacts = 0;
  std::vector<double> edges;    // bin edges of f / f_mean (bins + 1, log-spaced)
  std::vector<double> density;  // probability density P(f / f_mean) per bin
  std::vector<int> counts;
};

// Bins from 1e-3 to the largest f / f_mean (at least 10); forces below the
// first edge are counted in the first bin.
ForceHistogram MakeForceHistogram(const std::vector<double>& forces, int bins, double time);

}  // namespace gyrocomp::core
