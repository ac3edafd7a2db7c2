// "Elastic" compaction (docs/physics.md section 7, Fig. 5): the solid-fraction
// change of a hexagonal close packing whose contacts all overlap by the
// Hertz overlap under the applied pressure.
#pragma once

#include <cstdint>

#include "gyrocomp/core/material.h"

namespace gyrocomp::core::analysis {

// delta_n from F_c = 0.25 sigma pi d^2 = k_n delta_n^(3/2), k_n = (4/3) E* sqrt(d / 4),
// for two equal spheres of diameter d of material m.
double HertzOverlapUnderPressure(double pressure, double diameter, const Material& m);

// Delta phi_e of the HCP cell for overlap delta_n / r (r = d / 2) in closed
// form: the cell shrinks by (d - delta)/d per axis and each sphere loses
// six lens volumes (12 contacts, each lens shared by two). Valid while the
// lenses do not intersect (delta / r below 2 - sqrt(3), about 0.27; NaN above).
double HcpSolidFractionChangeClosedForm(double overlap_ratio);

struct MonteCarloEstimate {
  double value = 0.0;
  double standard_error = 0.0;
  std::int64_t samples = 0;
};

// The same by Monte Carlo: uniform points in the periodic HCP cell, counted
// inside the union of spheres; reproducible for a seed.
MonteCarloEstimate HcpSolidFractionChangeMonteCarlo(double overlap_ratio, std::int64_t samples,
                                                    std::uint64_t seed);

struct ElasticCompaction {
  double overlap = 0.0;        // delta_n, m
  double overlap_ratio = 0.0;  // delta_n / r
  double delta_phi = 0.0;      // closed form
  MonteCarloEstimate monte_carlo;
};

ElasticCompaction ComputeElasticCompaction(double pressure, double diameter, const Material& m,
                                           std::int64_t samples = 2'000'000,
                                           std::uint64_t seed = 1);

}  // namespace gyrocomp::core::analysis
