// Everything a gyratory job reports beyond the raw curve: the elastic
// correction and the visco-plastic curve phi - Delta phi_e (PHYSICS.md
// section 7), and the compaction-law fits (section 6).
#pragma once

#include <vector>

#include "gyrocomp/core/analysis/compaction_fits.h"
#include "gyrocomp/core/analysis/elastic_compaction.h"
#include "gyrocomp/core/gyratory_scene.h"

namespace gyrocomp::core::analysis {

struct CompactionAnalysis {
  ElasticCompaction elastic;          // at the spec's pressure and (scaled) stiffness
  std::vector<double> visco_plastic;  // phi - Delta phi_e, one per sample
  double fit_start = 0.0;             // fits use t >= fit_start (after the loading transient), s
  FitReport fits;                     // phi against t
  FitResult per_gyration;             // log-linear phi against log10 N over completed gyrations
};

CompactionAnalysis AnalyzeCompaction(const GyratorySpec& spec, const GyratoryResult& result);

}  // namespace gyrocomp::core::analysis
