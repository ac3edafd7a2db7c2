// Everything a gyratory job reports beyond the raw curve: the elastic
// correction and the visco-plastic curve phi - Delta phi_e (docs/physics.md
// section 7), and the compaction-law fits (section 6).
#pragma once

#include <vector>

#include "gyrocomp/core/analysis/compaction_fits.h"
#include "gyrocomp/core/analysis/creep_slope.h"
#include "gyrocomp/core/analysis/elastic_compaction.h"
#include "gyrocomp/core/gyratory_scene.h"

namespace gyrocomp::core::analysis {

struct CompactionAnalysis {
  ElasticCompaction elastic;          // at the spec's pressure and (scaled) stiffness
  std::vector<double> visco_plastic;  // phi - Delta phi_e, one per sample
  // Fits and creep use t >= fit_start: the later of the plate pressure first
  // within 5% of sigma_n and load_time + kPostLoadingInertialTimes tau_i.
  double fit_start = 0.0;  // s
  FitReport fits;                     // phi against t
  FitResult per_gyration;             // log-linear phi against log10 N over completed gyrations
  // The slow stage's creep d phi / d ln t, of phi and of the core's phi.
  CreepSlope creep;
  CreepSlope core_creep;  // invalid where the specimen has no core
};

// The packing's response to the load: phi makes 90% of its loading rise by
// about 5 tau_i (tiny scene, tests/core knee test) to 15 tau_i (the default
// job), tau_i = d sqrt(rho / sigma_n); twice the latter is taken as over.
inline constexpr double kPostLoadingInertialTimes = 30.0;

CompactionAnalysis AnalyzeCompaction(const GyratorySpec& spec, const GyratoryResult& result);

}  // namespace gyrocomp::core::analysis
