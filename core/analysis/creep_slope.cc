#include "gyrocomp/core/analysis/creep_slope.h"

#include <algorithm>
#include <cmath>

namespace gyrocomp::core::analysis {

CreepSlope FitCreepSlope(const std::vector<double>& t, const std::vector<double>& phi,
                         double t_min, double t_max) {
  CreepSlope out;
  std::vector<double> x, y;
  for (std::size_t i = 0; i < t.size() && i < phi.size(); ++i) {
    if (t[i] > 0.0 && t[i] >= t_min && t[i] <= t_max && std::isfinite(phi[i])) {
      x.push_back(std::log(t[i]));
      y.push_back(phi[i]);
      if (out.points == 0) out.window_start = t[i];
      out.window_end = t[i];
      ++out.points;
    }
  }
  if (out.points < 3) return out;
  const double n = static_cast<double>(out.points);
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0)) return out;
  out.slope = sxy / sxx;
  std::vector<double> residual(x.size());
  double rss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    residual[i] = y[i] - my - out.slope * (x[i] - mx);
    rss += residual[i] * residual[i];
  }
  double lagged = 0.0;
  for (std::size_t i = 1; i < residual.size(); ++i) lagged += residual[i] * residual[i - 1];
  const double r = rss > 0.0 ? std::clamp(lagged / rss, 0.0, 0.99) : 0.0;
  out.residual_autocorrelation = r;
  const double ordinary = std::sqrt(rss / (n - 2.0) / sxx);
  out.standard_error = ordinary * std::sqrt((1.0 + r) / (1.0 - r));
  return out;
}

}  // namespace gyrocomp::core::analysis
