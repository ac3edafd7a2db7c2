// The fitted compaction laws of a result as a text table (`gyrocomp fit`):
// one row per law, and one for the per-gyration fit where there is one.
#pragma once

#include <string>

#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::cli {

// Columns LAW, AGAINST, PARAMETERS (value +- SE), RMSE, R^2, AIC, POINTS,
// WINDOW, IDENTIFIED; the best law is starred. A fit without a solution
// (nothing in its window, or the solver failed from every start) shows "-"
// for its parameters and scores, never numbers it does not have.
std::string FitsTable(const v1::CompactionFits& fits);

// "yes" for an identified law; "not identifiable on this window: <why>" for
// a solution the window does not determine (its numbers are kept); "not
// fitted (too few points: ...)" for a window without enough samples; "failed
// (<why>)" where the solver found no solution.
std::string FitStatus(const v1::CompactionFit& fit);

// "creep d phi / d ln t over t = a..b s: whole X +- SE, core Y +- SE\n", or
// empty for results stored without it.
std::string CreepLine(const v1::CompactionFits& fits);

}  // namespace gyrocomp::cli
