#include "fits_table.h"

#include <algorithm>
#include <cmath>

#include "format.h"
#include "table.h"

namespace gyrocomp::cli {
namespace {

std::string Parameters(const v1::CompactionFit& fit) {
  std::string out;
  for (const v1::FitParameter& p : fit.parameters()) {
    if (!out.empty()) out += "  ";
    out += p.name() + "=" + General(p.value()) + " +- " +
           (std::isfinite(p.standard_error()) ? General(p.standard_error(), 2) : "inf");
  }
  return out;
}

// True where the fit has a solution, converged or not: some parameter has
// a finite value (the solver's failures leave them all NaN, and their
// scores NaN, or 0 in results stored before that).
bool Solved(const v1::CompactionFit& fit) {
  return std::any_of(fit.parameters().begin(), fit.parameters().end(),
                     [](const v1::FitParameter& p) { return std::isfinite(p.value()); });
}

}  // namespace

std::string FitStatus(const v1::CompactionFit& fit) {
  // Results stored before the identifiable field: a converged fit with no message.
  if (fit.identifiable() || (fit.converged() && fit.message().empty())) return "yes";
  if (Solved(fit)) {
    // The message starts "not identifiable on this window: ..." (or is older).
    const std::string prefix = "not identifiable";
    return fit.message().rfind(prefix, 0) == 0 ? fit.message()
                                               : prefix + " (" + fit.message() + ")";
  }
  // A window with too few samples (a per-gyration fit of a run of one
  // gyration) is nothing to fit, not a failure of the fit.
  if (fit.message().rfind("too few points", 0) == 0) return "not fitted (" + fit.message() + ")";
  return "failed" + (fit.message().empty() ? std::string() : " (" + fit.message() + ")");
}

namespace {

void AddFitRow(Table* table, const v1::CompactionFit& fit, bool best, const std::string& against) {
  const std::string flag = FitStatus(fit);
  const std::string name = fit.law() + (best ? " *" : "");
  if (!fit.converged() && fit.points() == 0) {  // nothing was fitted
    table->AddRow({name, against, "-", "-", "-", "-", "0", "-", flag});
    return;
  }
  const std::string window = General(fit.window_start(), 3) + ".." + General(fit.window_end(), 3);
  if (!Solved(fit)) {  // a window, but no solution in it
    table->AddRow({name, against, "-", "-", "-", "-", std::to_string(fit.points()), window, flag});
    return;
  }
  table->AddRow({name, against, Parameters(fit), General(fit.rmse(), 3), Fixed(fit.r_squared(), 4),
                 General(fit.aic(), 5), std::to_string(fit.points()), window, flag});
}

}  // namespace

std::string CreepLine(const v1::CompactionFits& fits) {
  if (!fits.has_creep() || fits.creep().points() < 3) return "";
  auto slope = [](const v1::CreepSlope& c) {
    return General(c.slope(), 3) + " +- " + General(c.standard_error(), 2);
  };
  std::string out = "creep d phi / d ln t over t = " + General(fits.creep().window_start(), 3) +
                    ".." + General(fits.creep().window_end(), 3) +
                    " s: whole " + slope(fits.creep());
  if (fits.has_core_creep()) out += ", core " + slope(fits.core_creep());
  return out + "\n";
}

std::string FitsTable(const v1::CompactionFits& fits) {
  Table table({"LAW", "AGAINST", "PARAMETERS (value +- SE)", "RMSE", "R^2", "AIC", "POINTS",
               "WINDOW", "IDENTIFIED"});
  for (const v1::CompactionFit& fit : fits.laws()) {
    AddFitRow(&table, fit, fit.law() == fits.best(), "t [s]");
  }
  if (fits.has_per_gyration()) AddFitRow(&table, fits.per_gyration(), false, "log10 N");
  return table.ToString();
}

}  // namespace gyrocomp::cli
