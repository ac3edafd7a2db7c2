// Compaction-law fits (docs/physics.md section 6): Mehta's two exponentials,
// Knight's logarithmic law, the stretched exponential and the log-linear
// second stage, by bounded nonlinear least squares from several starts.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace gyrocomp::core::analysis {

enum class CompactionLaw { kMehta, kKnight, kStretchedExponential, kLogLinear };

// "mehta", "knight", "stretched_exponential", "log_linear".
std::string LawName(CompactionLaw law);

struct FitParameter {
  std::string name;          // e.g. "a0", "phi_f", "tau"
  double value = 0.0;
  double standard_error = 0.0;  // from the Jacobian at the optimum; inf if not identifiable
  double lower = 0.0;        // the bounds the fit was held to
  double upper = 0.0;
};

struct FitResult {
  CompactionLaw law = CompactionLaw::kMehta;
  bool converged = false;
  // The window determines the law's parameters: converged, no two parameters
  // correlated beyond kCorrelationLimit, and every standard error below its
  // value. A fit with numbers that is not identifiable says why in `message`
  // ("not identifiable on this window: ..."), in a reader's words.
  bool identifiable = false;
  std::string message;       // why not, when not identifiable; empty otherwise
  // The largest |correlation| between two parameters at the optimum and
  // their names ("a1,a4"); NaN and empty where it could not be computed.
  double max_correlation = std::numeric_limits<double>::quiet_NaN();
  std::string most_correlated;
  std::vector<FitParameter> parameters;
  // NaN where nothing was fitted (too few points, the solver failed from
  // every start), so that a failed fit never reads as a perfect one.
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double r_squared = std::numeric_limits<double>::quiet_NaN();
  double aic = std::numeric_limits<double>::quiet_NaN();  // n ln(RSS / n) + 2 k
  std::size_t points = 0;
  double t_min = 0.0;        // the window actually fitted
  double t_max = 0.0;
};

// Parameters correlated beyond this are not determined separately by the window.
inline constexpr double kCorrelationLimit = 0.999;

// A fit that found a solution (finite parameters and scores), identifiable or not.
bool HasSolution(const FitResult& fit);

struct FitOptions {
  double t_min = 0.0;  // fit only samples with t_min <= t <= t_max
  double t_max = std::numeric_limits<double>::infinity();
  int starts = 8;      // starting points per law
};

// phi(t) of a fitted law (t in the same unit as the fit; log_linear uses log10 t).
double Evaluate(const FitResult& fit, double t);

FitResult FitMehta(const std::vector<double>& t, const std::vector<double>& phi,
                   const FitOptions& options = {});
FitResult FitKnight(const std::vector<double>& t, const std::vector<double>& phi,
                    const FitOptions& options = {});
FitResult FitStretchedExponential(const std::vector<double>& t, const std::vector<double>& phi,
                                  const FitOptions& options = {});
FitResult FitLogLinear(const std::vector<double>& t, const std::vector<double>& phi,
                       const FitOptions& options = {});

struct FitReport {
  std::vector<FitResult> fits;  // the four laws, in the order above
  std::string best;             // lowest AIC among the identifiable, or empty
};

FitReport FitAllLaws(const std::vector<double>& t, const std::vector<double>& phi,
                     const FitOptions& options = {});

}  // namespace gyrocomp::core::analysis
