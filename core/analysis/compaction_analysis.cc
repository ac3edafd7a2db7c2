#include "gyrocomp/core/analysis/compaction_analysis.h"

#include <algorithm>
#include <cmath>

namespace gyrocomp::core::analysis {
namespace {

// The loading transient ends when the plate pressure first settles within
// this fraction of its target.
constexpr double kTransientTolerance = 0.05;

double FitStart(const GyratorySpec& spec, const GyratoryResult& result) {
  const double load_time = GyratoryLoadTime(spec);
  const double response = load_time + kPostLoadingInertialTimes * result.time_scales.inertial_time;
  double settled = load_time;
  for (const CompactionSample& s : result.samples) {
    if (s.time > load_time && std::abs(s.pressure / spec.pressure - 1.0) < kTransientTolerance) {
      settled = s.time;
      break;
    }
  }
  // On a sample, so that the window's first point is the start.
  const double start = std::max(settled, response);
  for (const CompactionSample& s : result.samples) {
    if (s.time >= start) return s.time;
  }
  return start;
}

}  // namespace

CompactionAnalysis AnalyzeCompaction(const GyratorySpec& spec, const GyratoryResult& result) {
  CompactionAnalysis a;
  Material simulated = spec.material;
  simulated.youngs_modulus *= spec.stiffness_scale;
  a.elastic = ComputeElasticCompaction(spec.pressure, spec.mean_diameter, simulated);
  a.visco_plastic.reserve(result.samples.size());
  for (const CompactionSample& s : result.samples) {
    a.visco_plastic.push_back(s.solid_fraction - a.elastic.delta_phi);
  }

  a.fit_start = FitStart(spec, result);
  std::vector<double> t, phi;
  for (const CompactionSample& s : result.samples) {
    t.push_back(s.time);
    phi.push_back(s.solid_fraction);
  }
  FitOptions options;
  options.t_min = a.fit_start;
  a.fits = FitAllLaws(t, phi, options);

  a.creep = FitCreepSlope(t, phi, a.fit_start);
  std::vector<double> core;
  for (const CompactionSample& s : result.samples) core.push_back(s.core_solid_fraction);
  a.core_creep = FitCreepSlope(t, core, a.fit_start);

  // Labs plot density against log N: the log-linear law over completed gyrations.
  std::vector<double> n, phi_n;
  for (const GyrationRow& row : result.gyrations) {
    if (row.gyration < 1) continue;
    n.push_back(row.gyration);
    phi_n.push_back(row.solid_fraction);
  }
  a.per_gyration = FitLogLinear(n, phi_n);
  return a;
}

}  // namespace gyrocomp::core::analysis
