#include "gyrocomp/core/force_histogram.h"

#include <algorithm>
#include <cmath>

namespace gyrocomp::core {

ForceHistogram MakeForceHistogram(const std::vector<double>& forces, int bins, double time) {
  ForceHistogram h;
  h.time = time;
  h.contacts = static_cast<int>(forces.size());
  if (forces.empty() || bins < 1) return h;
  double sum = 0.0, largest = 0.0;
  for (double f : forces) {
    sum += f;
    largest = std::max(largest, f);
  }
  h.mean_force = sum / static_cast<double>(forces.size());
  if (!(h.mean_force > 0.0)) return h;
  const double lo = 1e-3;
  const double hi = std::max(10.0, largest / h.mean_force * 1.0001);
  const double step = std::log(hi / lo) / bins;
  h.edges.resize(static_cast<std::size_t>(bins) + 1);
  for (int k = 0; k <= bins; ++k) h.edges[k] = lo * std::exp(step * k);
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  for (double f : forces) {
    const double x = f / h.mean_force;
    int k = x <= lo ? 0 : static_cast<int>(std::log(x / lo) / step);
    k = std::clamp(k, 0, bins - 1);
    ++h.counts[static_cast<std::size_t>(k)];
  }
  h.density.resize(static_cast<std::size_t>(bins));
  const double n = static_cast<double>(forces.size());
  for (int k = 0; k < bins; ++k) {
    h.density[k] = h.counts[k] / (n * (h.edges[k + 1] - h.edges[k]));
  }
  return h;
}

}  // namespace gyrocomp::core
