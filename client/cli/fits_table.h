// The fitted compaction laws of a result as a text table (`gyrocomp fit`):
// one row per law, and one for the per-gyration fit where there is one.
#pragma once

#include <string>

#include "gyrocomp/v1/result.pb.h"

namespace gyrocomp::cli {

// Columns LAW, AGAINST, PARAMETERS (value +- SE), RMSE, R^2, AIC, POINTS,
// WINDOW, CONVERGED; the best law is starred. A fit without a solution
// (nothing in its window, or the solver failed from every start) shows "-"
// for its parameters and scores, never numbers it does not have.
std::string FitsTable(const v1::CompactionFits& fits);

}  // namespace gyrocomp::cli
