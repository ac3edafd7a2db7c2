#include "gyrocomp/core/analysis/compaction_fits.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unsupported/Eigen/LevenbergMarquardt>
#include <utility>

namespace gyrocomp::core::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Every tunable of the fits, with why it has its value.
struct FitTuning {
  // A parameter whose position in its (possibly log) range is closer than this
  // to an end has been pushed there by the data: the law does not fit interior.
  double edge = 1e-4;
  // Where no start converged: a parameter this close to an end (in the same
  // measure) at the lowest point reached is said to head for that bound.
  double heading = 1e-2;
  // Starting points are placed at least this far inside their range, where the
  // logistic is not flat.
  double start_margin = 1e-3;
  // Time scales may sit this far outside the sampled times: a tau below a tenth
  // of the first positive sample or above 100 x the last is not resolved.
  double tau_below_first_sample = 0.1;
  double tau_above_last_sample = 100.0;
  // Knight's B, in log scale: below 1e-4 or above 1e4 the law degenerates into
  // fewer identifiable combinations (phi_f - dphi and dphi B, or dphi / B).
  double knight_b_lower = 1e-4;
  double knight_b_upper = 1e4;
  // Log-spaced taus of the starting grid, between the first positive and the last time.
  int grid_taus = 12;
  // Solver: tight tolerances so that parameters run onto a bound when the data push.
  double tolerance = 1e-12;
  int evaluations_per_parameter = 400;
  // Relative singular value below which J^T J counts as singular.
  double singular_rcond = 1e-10;
};
constexpr FitTuning kTuning;

// A bounded parameter. The solver works on an unbounded u; the value is
// p = lower + (upper - lower) s or, for scales, log p = log lower + (log upper
// - log lower) s, with s = logistic(u) in (0, 1). `lower_from` names an earlier
// parameter whose value is this one's lower bound (Mehta's a5 >= a3).
struct ParameterSpec {
  std::string name;
  double lower = 0.0;
  double upper = 1.0;
  bool log_scale = false;
  int lower_from = -1;
};

// phi(t; p) for natural parameters p; fills the gradient d phi / d p when grad != nullptr.
using ModelFn = double (*)(double t, const double* p, double* grad);

struct LawSpec {
  CompactionLaw law;
  std::vector<ParameterSpec> parameters;
  ModelFn model;
};

double Logistic(double u) {
  if (u >= 0.0) return 1.0 / (1.0 + std::exp(-u));
  const double e = std::exp(u);
  return e / (1.0 + e);
}

// Natural parameters p, their positions s in the ranges, and dp/du.
struct Decoded {
  Eigen::VectorXd p;
  Eigen::VectorXd s;
  Eigen::VectorXd one_minus_s;
  Eigen::MatrixXd dp_du;
};

Decoded Decode(const LawSpec& spec, const Eigen::VectorXd& u) {
  const Eigen::Index k = u.size();
  Decoded d{Eigen::VectorXd(k), Eigen::VectorXd(k), Eigen::VectorXd(k),
            Eigen::MatrixXd::Zero(k, k)};
  for (Eigen::Index i = 0; i < k; ++i) {
    const ParameterSpec& ps = spec.parameters[static_cast<std::size_t>(i)];
    const double s = Logistic(u[i]);
    const double one_minus_s = Logistic(-u[i]);
    const double ds_du = s * one_minus_s;
    d.s[i] = s;
    d.one_minus_s[i] = one_minus_s;
    const bool dependent = ps.lower_from >= 0;
    const double lower = dependent ? d.p[ps.lower_from] : ps.lower;
    if (ps.log_scale) {
      const double log_lower = std::log(lower);
      const double span = std::log(ps.upper) - log_lower;
      d.p[i] = std::exp(log_lower + span * s);
      d.dp_du(i, i) = d.p[i] * span * ds_du;
      // log p_i = (1 - s) log p_j + s log upper.
      if (dependent) d.dp_du.row(i) += d.p[i] * one_minus_s / lower * d.dp_du.row(ps.lower_from);
    } else {
      d.p[i] = lower + (ps.upper - lower) * s;
      d.dp_du(i, i) += (ps.upper - lower) * ds_du;
      if (dependent) d.dp_du.row(i) += one_minus_s * d.dp_du.row(ps.lower_from);
    }
  }
  return d;
}

// The u that decodes to p, each held start_margin inside its range.
Eigen::VectorXd Encode(const LawSpec& spec, const std::vector<double>& p) {
  const std::size_t k = spec.parameters.size();
  Eigen::VectorXd u(static_cast<Eigen::Index>(k));
  std::vector<double> held(k);
  for (std::size_t i = 0; i < k; ++i) {
    const ParameterSpec& ps = spec.parameters[i];
    const double lower =
        ps.lower_from >= 0 ? held[static_cast<std::size_t>(ps.lower_from)] : ps.lower;
    double s = ps.log_scale ? std::log(p[i] / lower) / std::log(ps.upper / lower)
                            : (p[i] - lower) / (ps.upper - lower);
    if (!std::isfinite(s)) s = 0.5;
    s = std::clamp(s, kTuning.start_margin, 1.0 - kTuning.start_margin);
    held[i] = ps.log_scale ? lower * std::pow(ps.upper / lower, s) : lower + (ps.upper - lower) * s;
    u[static_cast<Eigen::Index>(i)] = std::log(s / (1.0 - s));
  }
  return u;
}

// Residuals model - phi as functions of u, for Eigen's Levenberg-Marquardt.
class Residuals : public Eigen::DenseFunctor<double> {
 public:
  Residuals(const LawSpec& spec, const Eigen::VectorXd& t, const Eigen::VectorXd& phi)
      : Eigen::DenseFunctor<double>(static_cast<int>(spec.parameters.size()),
                                    static_cast<int>(t.size())),
        spec_(spec),
        t_(t),
        phi_(phi) {}

  int operator()(const Eigen::VectorXd& u, Eigen::VectorXd& r) const {
    const Decoded d = Decode(spec_, u);
    for (Eigen::Index i = 0; i < t_.size(); ++i) {
      r[i] = spec_.model(t_[i], d.p.data(), nullptr) - phi_[i];
    }
    return r.allFinite() ? 0 : -1;  // a negative return stops the solver
  }

  int df(const Eigen::VectorXd& u, Eigen::MatrixXd& jacobian) const {
    const Decoded d = Decode(spec_, u);
    jacobian = NaturalJacobian(d.p) * d.dp_du;
    return jacobian.allFinite() ? 0 : -1;
  }

  // d residual / d p in the natural parameters: what the standard errors need.
  Eigen::MatrixXd NaturalJacobian(const Eigen::VectorXd& p) const {
    Eigen::MatrixXd j(t_.size(), p.size());
    Eigen::VectorXd grad(p.size());
    for (Eigen::Index i = 0; i < t_.size(); ++i) {
      spec_.model(t_[i], p.data(), grad.data());
      j.row(i) = grad.transpose();
    }
    return j;
  }

 private:
  const LawSpec& spec_;
  const Eigen::VectorXd& t_;
  const Eigen::VectorXd& phi_;
};

// ---- the laws, in natural parameters ------------------------------------

// a0 - a1 exp(-a3 t) - a4 exp(-a5 t); p = (a0, a1, a3, a4, a5), a3 <= a5.
double Mehta(double t, const double* p, double* grad) {
  const double e1 = std::exp(-p[2] * t);
  const double e2 = std::exp(-p[4] * t);
  if (grad != nullptr) {
    grad[0] = 1.0;
    grad[1] = -e1;
    grad[2] = p[1] * t * e1;
    grad[3] = -e2;
    grad[4] = p[3] * t * e2;
  }
  return p[0] - p[1] * e1 - p[3] * e2;
}

// phi_f - dphi_inf / (1 + B ln(1 + t / tau)); p = (phi_f, dphi_inf, B, tau).
double Knight(double t, const double* p, double* grad) {
  const double log_term = std::log1p(t / p[3]);
  const double denominator = 1.0 + p[2] * log_term;
  if (grad != nullptr) {
    const double d2 = denominator * denominator;
    grad[0] = 1.0;
    grad[1] = -1.0 / denominator;
    grad[2] = p[1] * log_term / d2;
    grad[3] = -p[1] * p[2] * t / (d2 * p[3] * (p[3] + t));
  }
  return p[0] - p[1] / denominator;
}

// phi_f - (phi_f - phi_0) exp(-(t / tau)^beta); p = (phi_f, phi_0, tau, beta).
double StretchedExponential(double t, const double* p, double* grad) {
  const double x = t / p[2];
  const double z = x > 0.0 ? std::pow(x, p[3]) : 0.0;
  const double e = std::exp(-z);
  if (grad != nullptr) {
    const double amplitude = p[0] - p[1];
    grad[0] = 1.0 - e;
    grad[1] = e;
    grad[2] = -amplitude * e * p[3] * z / p[2];
    grad[3] = x > 0.0 ? amplitude * e * z * std::log(x) : 0.0;
  }
  return p[0] - (p[0] - p[1]) * e;
}

// ---- data ----------------------------------------------------------------

struct Window {
  Eigen::VectorXd t;
  Eigen::VectorXd phi;
  double t_min = 0.0;
  double t_max = 0.0;
  double t_first_positive = 0.0;  // 0 when none
  double total_sum_squares = 0.0;
};

std::string Format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

// Selects the samples in the window; returns an error message, or empty.
std::string SelectWindow(const std::vector<double>& t, const std::vector<double>& phi,
                         const FitOptions& options, bool positive_t_only, Window& w) {
  if (t.size() != phi.size()) {
    return "t and phi differ in length (" + std::to_string(t.size()) + " vs " +
           std::to_string(phi.size()) + ")";
  }
  if (std::isnan(options.t_min) || std::isnan(options.t_max) || options.t_min > options.t_max) {
    return "empty window: t_min " + Format(options.t_min) + " > t_max " + Format(options.t_max);
  }
  if (options.starts < 1)
    return "options.starts must be at least 1, got " + std::to_string(options.starts);
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) return "t[" + std::to_string(i) + "] is not finite";
    if (!std::isfinite(phi[i])) return "phi[" + std::to_string(i) + "] is not finite";
  }
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < options.t_min || t[i] > options.t_max) continue;
    if (positive_t_only && !(t[i] > 0.0)) continue;
    keep.push_back(i);
  }
  const auto n = static_cast<Eigen::Index>(keep.size());
  w.t.resize(n);
  w.phi.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    w.t[i] = t[keep[static_cast<std::size_t>(i)]];
    w.phi[i] = phi[keep[static_cast<std::size_t>(i)]];
  }
  if (n == 0) return "";
  w.t_min = w.t.minCoeff();
  w.t_max = w.t.maxCoeff();
  w.t_first_positive = kInf;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (w.t[i] > 0.0) w.t_first_positive = std::min(w.t_first_positive, w.t[i]);
  }
  if (!std::isfinite(w.t_first_positive)) w.t_first_positive = 0.0;
  w.total_sum_squares = (w.phi.array() - w.phi.mean()).square().sum();
  return "";
}

// Checks that need the parameter count; returns an error message, or empty.
std::string CheckWindow(const Window& w, std::size_t k, bool needs_nonnegative_t) {
  const auto n = static_cast<std::size_t>(w.t.size());
  if (n <= k + 1) {
    return "too few points: " + std::to_string(n) + " in the window for " + std::to_string(k) +
           " parameters (need at least " + std::to_string(k + 2) + ")";
  }
  if (needs_nonnegative_t && w.t_min < 0.0)
    return "t must be >= 0 for this law, got " + Format(w.t_min);
  if (!(w.t_max > 0.0) || w.t_max == w.t_min) return "the window spans no time";
  if (!(w.phi.maxCoeff() - w.phi.minCoeff() > 1e-12)) {
    return "phi is constant over the window: nothing to fit (R^2 undefined)";
  }
  return "";
}

FitResult Failed(CompactionLaw law, std::string message) {
  FitResult r;
  r.law = law;
  r.converged = false;
  r.message = std::move(message);
  return r;
}

// Fills rmse, R^2, AIC and standard errors from the natural Jacobian at p.
// Returns false when J^T J is singular (standard errors then inf).
bool FillStatistics(const Eigen::MatrixXd& jacobian, double rss, const Window& w, FitResult& fit) {
  const auto n = static_cast<double>(w.t.size());
  const auto k = static_cast<double>(fit.parameters.size());
  fit.points = static_cast<std::size_t>(w.t.size());
  fit.t_min = w.t_min;
  fit.t_max = w.t_max;
  fit.rmse = std::sqrt(rss / n);
  fit.r_squared = 1.0 - rss / w.total_sum_squares;
  fit.aic = n * std::log(rss / n) + 2.0 * k;

  // Columns scaled to unit norm so that the rank test does not depend on units.
  const Eigen::VectorXd norms = jacobian.colwise().norm().transpose();
  bool singular = !(norms.minCoeff() > 0.0) || !norms.allFinite();
  if (!singular) {
    const Eigen::MatrixXd scaled = jacobian * norms.cwiseInverse().asDiagonal();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    singular = !(sv.minCoeff() > kTuning.singular_rcond * sv.maxCoeff());
    if (!singular) {
      // (J^T J)^-1 = D^-1 V S^-2 V^T D^-1.
      const Eigen::MatrixXd v = svd.matrixV() * sv.cwiseInverse().asDiagonal();
      const double s2 = rss / (n - k);
      for (Eigen::Index i = 0; i < v.rows(); ++i) {
        fit.parameters[static_cast<std::size_t>(i)].standard_error =
            std::sqrt(s2 * v.row(i).squaredNorm()) / norms[i];
      }
      // corr_ij = C_ij / sqrt(C_ii C_jj) with C = s2 D^-1 v v^T D^-1: the scales cancel.
      fit.max_correlation = 0.0;
      for (Eigen::Index i = 0; i < v.rows(); ++i) {
        for (Eigen::Index j = i + 1; j < v.rows(); ++j) {
          const double c = std::abs(v.row(i).dot(v.row(j))) / (v.row(i).norm() * v.row(j).norm());
          if (c > fit.max_correlation) {
            fit.max_correlation = c;
            fit.most_correlated = fit.parameters[static_cast<std::size_t>(i)].name + "," +
                                  fit.parameters[static_cast<std::size_t>(j)].name;
          }
        }
      }
    }
  }
  if (singular) {
    for (FitParameter& p : fit.parameters) p.standard_error = kInf;
  }
  return !singular;
}

std::string Significant(double v, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

// Sets fit.identifiable and, where a solution is not identifiable, explains
// why in a reader's words: how little phi moves over the window for the
// law's parameters, then which parameters the window leaves undetermined.
void JudgeIdentifiability(const Window& w, FitResult& fit) {
  fit.identifiable = false;
  if (!HasSolution(fit)) return;
  std::string why;
  auto add = [&why](const std::string& s) { why += (why.empty() ? "" : "; ") + s; };
  if (fit.max_correlation > kCorrelationLimit) {
    const std::string pair = fit.most_correlated;
    const std::size_t comma = pair.find(',');
    add(pair.substr(0, comma) + " and " + pair.substr(comma + 1) + " are correlated at " +
        Significant(fit.max_correlation, 6) + " (the window cannot tell them apart)");
  }
  for (const FitParameter& p : fit.parameters) {
    if (!(p.standard_error < std::abs(p.value))) {
      add(p.name + " = " + Significant(p.value, 3) + " +- " + Significant(p.standard_error, 2) +
          " (its error exceeds its value)");
    }
  }
  if (!fit.converged) add(fit.message);
  fit.identifiable = why.empty();
  if (fit.identifiable) {
    fit.message.clear();
    return;
  }
  const double rise = w.phi.maxCoeff() - w.phi.minCoeff();
  fit.message = "not identifiable on this window: phi changes by " + Significant(rise, 2) +
                " over t = " + Significant(w.t_min, 3) + " to " + Significant(w.t_max, 3) +
                " s, too little to fix this law's " + std::to_string(fit.parameters.size()) +
                " parameters: " + why;
}

bool IsSolverSuccess(Eigen::LevenbergMarquardtSpace::Status status) {
  namespace lm = Eigen::LevenbergMarquardtSpace;
  switch (status) {
    case lm::RelativeReductionTooSmall:
    case lm::RelativeErrorTooSmall:
    case lm::RelativeErrorAndReductionTooSmall:
    case lm::CosinusTooSmall:
    case lm::FtolTooSmall:  // tolerances below machine precision: as good as it gets
    case lm::XtolTooSmall:
    case lm::GtolTooSmall:
      return true;
    default:
      return false;
  }
}

// Starting values for a law: a coarse grid over its nonlinear parameters,
// each with the linear ones solved by least squares (clamped to their bounds).
// `basis` builds the design matrix of the linear parameters at one grid point;
// `assemble` combines grid point and linear solution into a full start.
struct Candidate {
  double rss;
  std::vector<double> p;
};

template <typename Basis, typename Assemble>
void AddCandidate(const LawSpec& spec, const Window& w, const std::vector<double>& nonlinear,
                  Basis basis, Assemble assemble, std::vector<Candidate>& out) {
  const Eigen::MatrixXd a = basis(nonlinear);
  if (!a.allFinite()) return;
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(w.phi);
  std::vector<double> p = assemble(nonlinear, c);
  // Clamp into range through the encoding, then score the start actually used.
  const Decoded d = Decode(spec, Encode(spec, p));
  double rss = 0.0;
  for (Eigen::Index i = 0; i < w.t.size(); ++i) {
    const double r = spec.model(w.t[i], d.p.data(), nullptr) - w.phi[i];
    rss += r * r;
  }
  if (!std::isfinite(rss)) return;
  out.push_back({rss, std::vector<double>(d.p.data(), d.p.data() + d.p.size())});
}

std::vector<double> LogSpaced(double lo, double hi, int count) {
  std::vector<double> v;
  for (int i = 0; i < count; ++i) {
    const double f = count == 1 ? 0.5 : static_cast<double>(i) / (count - 1);
    v.push_back(lo * std::pow(hi / lo, f));
  }
  return v;
}

// The grid's taus: log-spaced over the sampled times.
std::vector<double> GridTaus(const Window& w) {
  return LogSpaced(w.t_first_positive, w.t_max, kTuning.grid_taus);
}

struct TimeBounds {
  double tau_lower;
  double tau_upper;
};

TimeBounds Taus(const Window& w) {
  return {kTuning.tau_below_first_sample * w.t_first_positive,
          kTuning.tau_above_last_sample * w.t_max};
}

// Runs LM from the best `starts` candidates; fills the fit from the best
// successful one and applies the convergence checks.
FitResult Solve(const LawSpec& spec, const Window& w, std::vector<Candidate> candidates,
                int starts) {
  FitResult fit;
  fit.law = spec.law;
  fit.points = static_cast<std::size_t>(w.t.size());
  fit.t_min = w.t_min;
  fit.t_max = w.t_max;
  for (const ParameterSpec& ps : spec.parameters) {
    fit.parameters.push_back({ps.name, kNaN, kInf, ps.lower, ps.upper});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.rss < b.rss; });
  if (candidates.empty()) {
    fit.message = "no finite starting point";
    return fit;
  }
  if (candidates.size() > static_cast<std::size_t>(starts))
    candidates.resize(static_cast<std::size_t>(starts));

  Residuals residuals(spec, w.t, w.phi);
  const Eigen::Index k = static_cast<Eigen::Index>(spec.parameters.size());
  double best_rss = kInf;
  Eigen::VectorXd best_u;
  // Where every start runs out of evaluations (a law degenerate on the
  // window creeps along a valley, mostly towards a bound), the lowest point
  // reached: reported, never as converged, with where it was heading.
  double unfinished_rss = kInf;
  Eigen::VectorXd unfinished_u;
  const int evaluations = kTuning.evaluations_per_parameter * static_cast<int>(k);
  std::string last_status;
  for (const Candidate& c : candidates) {
    Eigen::VectorXd u = Encode(spec, c.p);
    Eigen::LevenbergMarquardt<Residuals> lm(residuals);
    lm.setFtol(kTuning.tolerance);
    lm.setXtol(kTuning.tolerance);
    lm.setMaxfev(evaluations);
    const Eigen::LevenbergMarquardtSpace::Status status = lm.minimize(u);
    Eigen::VectorXd r(w.t.size());
    const double rss =
        u.allFinite() && residuals(u, r) == 0 && r.allFinite() ? r.squaredNorm() : kInf;
    const bool success = IsSolverSuccess(status) && std::isfinite(rss);
    if (!success) last_status = std::to_string(static_cast<int>(status));
    const bool ran_out = status == Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation;
    if (!success && !ran_out) continue;
    double& kept_rss = success ? best_rss : unfinished_rss;
    if (rss < kept_rss) {
      kept_rss = rss;
      (success ? best_u : unfinished_u) = u;
    }
  }
  const bool unfinished = !std::isfinite(best_rss) && std::isfinite(unfinished_rss);
  if (unfinished) {
    best_rss = unfinished_rss;
    best_u = unfinished_u;
  }
  if (!std::isfinite(best_rss)) {
    fit.message = "the solver failed from all " + std::to_string(candidates.size()) +
                  " starts (last Eigen LM status " + last_status + ")";
    return fit;
  }

  const Decoded d = Decode(spec, best_u);
  for (Eigen::Index i = 0; i < k; ++i) {
    FitParameter& p = fit.parameters[static_cast<std::size_t>(i)];
    p.value = d.p[i];
  }
  const bool identifiable = FillStatistics(residuals.NaturalJacobian(d.p), best_rss, w, fit);

  std::string problems;
  auto add = [&problems](const std::string& s) { problems += (problems.empty() ? "" : "; ") + s; };
  if (unfinished) {
    add("no start converged within " + std::to_string(evaluations) +
        " evaluations (the residual still falls, slowly: the law's parameters are nearly "
        "degenerate on this window); the lowest point reached is shown");
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    const ParameterSpec& ps = spec.parameters[static_cast<std::size_t>(i)];
    const FitParameter& p = fit.parameters[static_cast<std::size_t>(i)];
    const bool low = d.s[i] < 0.5;
    const double from_end = low ? d.s[i] : d.one_minus_s[i];
    const std::string bound =
        std::string(low ? "lower" : "upper") + " bound " +
        (low ? (ps.lower_from >= 0 ? spec.parameters[static_cast<std::size_t>(ps.lower_from)].name
                                   : Format(ps.lower))
             : Format(ps.upper));
    if (from_end < kTuning.edge) {
      add(ps.name + " sits on its " + bound);
    } else if (unfinished && from_end < kTuning.heading) {
      add(ps.name + " heading for its " + bound);
    }
    if (!std::isfinite(p.value)) add(ps.name + " is not finite");
  }
  if (!identifiable) {
    add(std::string("J^T J is singular at the ") + (unfinished ? "point reached" : "optimum") +
        ": the parameters are not identifiable");
  }
  if (!std::isfinite(fit.rmse) || !std::isfinite(fit.r_squared) || !std::isfinite(fit.aic)) {
    add("non-finite goodness of fit (RSS " + Format(best_rss) + ")");
  }
  fit.converged = problems.empty();
  fit.message = problems;
  JudgeIdentifiability(w, fit);
  return fit;
}

}  // namespace

std::string LawName(CompactionLaw law) {
  switch (law) {
    case CompactionLaw::kMehta:
      return "mehta";
    case CompactionLaw::kKnight:
      return "knight";
    case CompactionLaw::kStretchedExponential:
      return "stretched_exponential";
    case CompactionLaw::kLogLinear:
      return "log_linear";
  }
  return "unknown";
}

bool HasSolution(const FitResult& fit) {
  for (const FitParameter& p : fit.parameters) {
    if (!std::isfinite(p.value)) return false;
  }
  return !fit.parameters.empty() && std::isfinite(fit.rmse) && std::isfinite(fit.r_squared) &&
         std::isfinite(fit.aic);
}

double Evaluate(const FitResult& fit, double t) {
  std::vector<double> values;
  for (const FitParameter& fp : fit.parameters) values.push_back(fp.value);
  const double* p = values.data();
  switch (fit.law) {
    case CompactionLaw::kMehta:
      return values.size() == 5 ? Mehta(t, p, nullptr) : kNaN;
    case CompactionLaw::kKnight:
      return values.size() == 4 && t > -p[3] ? Knight(t, p, nullptr) : kNaN;
    case CompactionLaw::kStretchedExponential:
      return values.size() == 4 && t >= 0.0 ? StretchedExponential(t, p, nullptr) : kNaN;
    case CompactionLaw::kLogLinear:
      return values.size() == 2 && t > 0.0 ? p[0] + p[1] * std::log10(t) : kNaN;
  }
  return kNaN;
}

// Mehta: a3 is the slow rate and a5 the fast one (a3 <= a5, enforced by
// taking a3 as a5's lower bound) so that the two exponentials cannot swap.
// Amplitudes a1, a4 >= 0 (compaction); rates are 1 / tau within the tau bounds.
FitResult FitMehta(const std::vector<double>& t, const std::vector<double>& phi,
                   const FitOptions& options) {
  constexpr CompactionLaw kLaw = CompactionLaw::kMehta;
  Window w;
  if (std::string e = SelectWindow(t, phi, options, false, w); !e.empty()) return Failed(kLaw, e);
  if (std::string e = CheckWindow(w, 5, true); !e.empty()) return Failed(kLaw, e);
  const TimeBounds tb = Taus(w);
  const double rate_lower = 1.0 / tb.tau_upper;
  const double rate_upper = 1.0 / tb.tau_lower;
  const LawSpec spec{kLaw,
                     {{"a0", 0.0, 1.0},
                      {"a1", 0.0, 1.0},
                      {"a3", rate_lower, rate_upper, true},
                      {"a4", 0.0, 1.0},
                      {"a5", rate_lower, rate_upper, true, 2}},
                     Mehta};
  std::vector<Candidate> candidates;
  const std::vector<double> taus = GridTaus(w);
  for (std::size_t slow = 0; slow < taus.size(); ++slow) {
    for (std::size_t fast = 0; fast < slow; ++fast) {
      AddCandidate(
          spec, w, {1.0 / taus[slow], 1.0 / taus[fast]},
          [&w](const std::vector<double>& rates) {
            Eigen::MatrixXd a(w.t.size(), 3);
            a.col(0).setOnes();
            a.col(1) = -(-rates[0] * w.t.array()).exp();
            a.col(2) = -(-rates[1] * w.t.array()).exp();
            return a;
          },
          [](const std::vector<double>& rates, const Eigen::VectorXd& c) {
            return std::vector<double>{c[0], c[1], rates[0], c[2], rates[1]};
          },
          candidates);
    }
  }
  // a5 is reported with the numeric range it may take (its running lower bound is a3).
  return Solve(spec, w, std::move(candidates), options.starts);
}

FitResult FitKnight(const std::vector<double>& t, const std::vector<double>& phi,
                    const FitOptions& options) {
  constexpr CompactionLaw kLaw = CompactionLaw::kKnight;
  Window w;
  if (std::string e = SelectWindow(t, phi, options, false, w); !e.empty()) return Failed(kLaw, e);
  if (std::string e = CheckWindow(w, 4, true); !e.empty()) return Failed(kLaw, e);
  const TimeBounds tb = Taus(w);
  const LawSpec spec{kLaw,
                     {{"phi_f", 0.0, 1.0},
                      {"dphi_inf", 0.0, 1.0},
                      {"B", kTuning.knight_b_lower, kTuning.knight_b_upper, true},
                      {"tau", tb.tau_lower, tb.tau_upper, true}},
                     Knight};
  std::vector<Candidate> candidates;
  for (double tau : GridTaus(w)) {
    for (double b : LogSpaced(0.03, 30.0, 7)) {
      AddCandidate(
          spec, w, {b, tau},
          [&w](const std::vector<double>& q) {
            Eigen::MatrixXd a(w.t.size(), 2);
            a.col(0).setOnes();
            a.col(1) = -(1.0 + q[0] * (w.t.array() / q[1]).log1p()).inverse();
            return a;
          },
          [](const std::vector<double>& q, const Eigen::VectorXd& c) {
            return std::vector<double>{c[0], c[1], q[0], q[1]};
          },
          candidates);
    }
  }
  return Solve(spec, w, std::move(candidates), options.starts);
}

FitResult FitStretchedExponential(const std::vector<double>& t, const std::vector<double>& phi,
                                  const FitOptions& options) {
  constexpr CompactionLaw kLaw = CompactionLaw::kStretchedExponential;
  Window w;
  if (std::string e = SelectWindow(t, phi, options, false, w); !e.empty()) return Failed(kLaw, e);
  if (std::string e = CheckWindow(w, 4, true); !e.empty()) return Failed(kLaw, e);
  const TimeBounds tb = Taus(w);
  const LawSpec spec{kLaw,
                     {{"phi_f", 0.0, 1.0},
                      {"phi_0", 0.0, 1.0},
                      {"tau", tb.tau_lower, tb.tau_upper, true},
                      {"beta", 0.0, 2.0}},  // (0, 2]: the logistic never reaches 0
                     StretchedExponential};
  std::vector<Candidate> candidates;
  for (double tau : GridTaus(w)) {
    for (double beta : {0.3, 0.5, 0.7, 1.0, 1.5}) {
      AddCandidate(
          spec, w, {tau, beta},
          [&w](const std::vector<double>& q) {
            // phi = phi_f (1 - E) + phi_0 E.
            Eigen::MatrixXd a(w.t.size(), 2);
            const Eigen::ArrayXd e = (-(w.t.array() / q[0]).pow(q[1])).exp();
            a.col(0) = 1.0 - e;
            a.col(1) = e;
            return a;
          },
          [](const std::vector<double>& q, const Eigen::VectorXd& c) {
            return std::vector<double>{c[0], c[1], q[0], q[1]};
          },
          candidates);
    }
  }
  return Solve(spec, w, std::move(candidates), options.starts);
}

// Linear in (a, k): ordinary least squares, no bounds.
FitResult FitLogLinear(const std::vector<double>& t, const std::vector<double>& phi,
                       const FitOptions& options) {
  constexpr CompactionLaw kLaw = CompactionLaw::kLogLinear;
  Window w;
  if (std::string e = SelectWindow(t, phi, options, true, w); !e.empty()) return Failed(kLaw, e);
  if (std::string e = CheckWindow(w, 2, false); !e.empty()) return Failed(kLaw, e);
  FitResult fit;
  fit.law = kLaw;
  fit.parameters = {{"a", kNaN, kInf, -kInf, kInf}, {"k", kNaN, kInf, -kInf, kInf}};
  Eigen::MatrixXd a(w.t.size(), 2);
  a.col(0).setOnes();
  a.col(1) = w.t.array().log10();
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(w.phi);
  fit.parameters[0].value = c[0];
  fit.parameters[1].value = c[1];
  const double rss = (a * c - w.phi).squaredNorm();
  const bool identifiable = FillStatistics(a, rss, w, fit);
  std::string problems;
  if (!identifiable) problems = "all samples share one t: the slope is not identifiable";
  if (!c.allFinite() || !std::isfinite(fit.aic) || !std::isfinite(fit.r_squared)) {
    problems +=
        (problems.empty() ? "" : "; ") + std::string("non-finite fit (RSS ") + Format(rss) + ")";
  }
  fit.converged = problems.empty();
  fit.message = problems;
  JudgeIdentifiability(w, fit);
  return fit;
}

FitReport FitAllLaws(const std::vector<double>& t, const std::vector<double>& phi,
                     const FitOptions& options) {
  FitReport report;
  report.fits = {FitMehta(t, phi, options), FitKnight(t, phi, options),
                 FitStretchedExponential(t, phi, options), FitLogLinear(t, phi, options)};
  double best_aic = kInf;
  for (const FitResult& f : report.fits) {
    if (f.identifiable && f.aic < best_aic) {
      best_aic = f.aic;
      report.best = LawName(f.law);
    }
  }
  return report;
}

}  // namespace gyrocomp::core::analysis
