// A gyratory result's tables as CSV, from the API's message alone, so that
// the CLI (`gyrocomp result --csv`), gyrocomp-sim (--curve-csv,
// --gyrations-csv) and whatever else reads a result write the same
// columns: one header row with units in the column names, then one row per
// sample, per gyration or per histogram bin. Numbers are the shortest text
// that reads back as the same double (after the unit conversion of the _mm
// and _kpa columns); an unset value is an empty cell.
#pragma once

#include <string>

#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::result_csv {

// t_s, t_hat, t_tilde, gyrations, height_mm, solid_fraction,
// visco_plastic_solid_fraction (empty when not analysed), pressure_kpa,
// pressure_rms_kpa, coordination, kinetic_energy_j, max_overlap_ratio,
// core_solid_fraction (empty where the specimen has no core).
std::string CurveCsv(const v1::GyratoryResult& result);
// gyration, t_s, height_mm, solid_fraction, air_voids_percent.
std::string GyrationsCsv(const v1::GyratoryResult& result);
// t_s, bin, f_over_mean_low, f_over_mean_high, density, count: every histogram's bins.
std::string HistogramsCsv(const v1::GyratoryResult& result);

// The shortest text that reads back as the same double.
std::string Exact(double value);

}  // namespace gyrocomp::result_csv
