// Everything a gyratory job reports beyond the raw curve: the elastic
// correction and the visco-plastic curve phi - Delta phi_e (PHYSICS.md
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
  double fit_start = 0.0;             // fits use t >= fit_start (after the loading transient), s
  FitReport fits;                     // phi against t
  FitResult per_gyration;             // log-linear phi against log10 N over completed gyrations
  // The slow stage: from the later of fit_start and kPostLoadingInertialTimes
  // tau_i to the end, s; the creep d phi / d ln t of phi and of the core's phi there.
  double post_loading_start = 0.0;
  CreepSlope creep;
  CreepSlope core_creep;  // invalid where the specimen has no core
};

// The packing's response to the load lasts a few tens of inertial times
// tau_i = d sqrt(rho / sigma_n) once the load is on (tests/core, knee test).
inline constexpr double kPostLoadingInertialTimes = 30.0;

CompactionAnalysis AnalyzeCompaction(const GyratorySpec& spec, const GyratoryResult& result);

}  // namespace gyrocomp::core::analysis
