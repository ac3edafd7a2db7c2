// A gyratory result as CSV: one header row with units in the column names,
// then one row per sample (or per gyration). Numbers round-trip exactly
// (%.17g). The columns are gyrocomp-sim's (--curve-csv, --gyrations-csv).
#pragma once

#include <string>

#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::cli {

// t_s, t_hat, t_tilde, gyrations, height_mm, solid_fraction,
// visco_plastic_solid_fraction (empty when not analysed), pressure_kpa,
// pressure_rms_kpa, coordination, kinetic_energy_j, max_overlap_ratio,
// core_solid_fraction (empty where the specimen has no core).
std::string CurveCsv(const v1::GyratoryResult& result);
// gyration, t_s, height_mm, solid_fraction, air_voids_percent.
std::string GyrationsCsv(const v1::GyratoryResult& result);
// t_s, bin, f_over_mean_low, f_over_mean_high, density, count: every histogram's bins.
std::string HistogramsCsv(const v1::GyratoryResult& result);

}  // namespace gyrocomp::cli
