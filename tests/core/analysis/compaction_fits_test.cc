// Compaction-law fits on synthetic curves: each law recovers the parameters
// it was generated with (within 4 standard errors, noise sigma 2e-4 on
// phi ~ 0.6), and the fits refuse what they cannot fit.
#include "gyrocomp/core/analysis/compaction_fits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "gyrocomp/core/random.h"

namespace gyrocomp::core::analysis {
namespace {

constexpr double kNoise = 2e-4;

// Normal deviates by Box-Muller on the project's deterministic generator.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : random_(seed) {}
  double Next() {
    const double u1 = 1.0 - random_.Uniform();  // (0, 1]
    const double u2 = random_.Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  Random random_;
};

std::vector<double> Linspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(lo + (hi - lo) * i / (n - 1));
  return v;
}

std::vector<double> Logspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  return v;
}

template <typename Law>
std::vector<double> Sample(const std::vector<double>& t, Law law, double noise,
                           std::uint64_t seed) {
  Gaussian g(seed);
  std::vector<double> phi;
  for (double ti : t) phi.push_back(law(ti) + noise * g.Next());
  return phi;
}

// Checks convergence, R^2 and that every parameter is within `k_se` standard
// errors of the truth; the standard errors must be finite and positive.
void ExpectRecovers(const FitResult& fit, const std::vector<double>& truth, double k_se = 4.0) {
  ASSERT_TRUE(fit.converged) << fit.message;
  EXPECT_TRUE(fit.message.empty());
  EXPECT_GT(fit.r_squared, 0.99);
  ASSERT_EQ(fit.parameters.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const FitParameter& p = fit.parameters[i];
    EXPECT_TRUE(std::isfinite(p.standard_error) && p.standard_error > 0.0) << p.name;
    EXPECT_NEAR(p.value, truth[i], k_se * p.standard_error)
        << p.name << " = " << p.value << " +- " << p.standard_error << ", truth " << truth[i];
    EXPECT_LE(p.lower, p.value) << p.name;
    EXPECT_GE(p.upper, p.value) << p.name;
  }
  // The residuals are the noise: RMSE close to sigma.
  EXPECT_NEAR(fit.rmse / kNoise, 1.0, 0.2);
}

TEST(FitMehta, RecoversTwoExponentials) {
  const double a0 = 0.64, a1 = 0.04, a3 = 0.03, a4 = 0.03, a5 = 0.4;
  const std::vector<double> t = Linspace(0.0, 150.0, 400);
  const auto phi = Sample(
      t, [&](double x) { return a0 - a1 * std::exp(-a3 * x) - a4 * std::exp(-a5 * x); }, kNoise,
      11);
  const FitResult fit = FitMehta(t, phi);
  EXPECT_EQ(fit.law, CompactionLaw::kMehta);
  ExpectRecovers(fit, {a0, a1, a3, a4, a5});
  EXPECT_EQ(fit.points, 400u);
  EXPECT_EQ(fit.t_min, 0.0);
  EXPECT_EQ(fit.t_max, 150.0);
  // a3 is the slow rate by construction.
  EXPECT_LT(fit.parameters[2].value, fit.parameters[4].value);
}

TEST(FitMehta, OrderIsTheSlowRateFirstWhateverTheStarts) {
  const std::vector<double> t = Linspace(0.0, 150.0, 300);
  const auto phi = Sample(
      t, [](double x) { return 0.63 - 0.02 * std::exp(-0.5 * x) - 0.05 * std::exp(-0.02 * x); },
      kNoise, 12);
  for (int starts : {1, 3, 8}) {
    const FitResult fit = FitMehta(t, phi, {.starts = starts});
    ASSERT_TRUE(fit.converged) << fit.message;
    EXPECT_NEAR(fit.parameters[2].value, 0.02, 4 * fit.parameters[2].standard_error);
    EXPECT_NEAR(fit.parameters[4].value, 0.5, 4 * fit.parameters[4].standard_error);
  }
}

TEST(FitMehta, OneExponentialIsNotTwo) {
  // The second exponential is not in the data: a rate or an amplitude must run
  // onto its bound, and the fit has to say so instead of returning it.
  const std::vector<double> t = Linspace(0.0, 100.0, 300);
  const auto phi = Sample(
      t, [](double x) { return 0.62 - 0.05 * std::exp(-0.05 * x); }, kNoise, 13);
  const FitResult fit = FitMehta(t, phi);
  EXPECT_FALSE(fit.converged);
  EXPECT_NE(fit.message.find("bound"), std::string::npos) << fit.message;
}

TEST(FitKnight, RecoversLogarithmicLaw) {
  const double phi_f = 0.66, dphi = 0.08, b = 0.6, tau = 2.0;
  const std::vector<double> t = Logspace(0.01, 1e4, 300);
  const auto phi = Sample(
      t, [&](double x) { return phi_f - dphi / (1.0 + b * std::log1p(x / tau)); }, kNoise, 21);
  const FitResult fit = FitKnight(t, phi);
  EXPECT_EQ(fit.law, CompactionLaw::kKnight);
  ExpectRecovers(fit, {phi_f, dphi, b, tau});
  EXPECT_GE(fit.parameters[2].lower, 0.0);  // B >= 0
}

TEST(FitStretchedExponential, RecoversParameters) {
  const double phi_f = 0.65, phi_0 = 0.57, tau = 50.0, beta = 0.6;
  const std::vector<double> t = Logspace(0.1, 1e4, 300);
  const auto phi = Sample(
      t, [&](double x) { return phi_f - (phi_f - phi_0) * std::exp(-std::pow(x / tau, beta)); },
      kNoise, 31);
  const FitResult fit = FitStretchedExponential(t, phi);
  EXPECT_EQ(fit.law, CompactionLaw::kStretchedExponential);
  ExpectRecovers(fit, {phi_f, phi_0, tau, beta});
  EXPECT_EQ(fit.parameters[3].upper, 2.0);
  EXPECT_GE(fit.parameters[3].lower, 0.0);
}

TEST(FitStretchedExponential, StandardErrorsMatchTheScatterOverNoise) {
  // The reported standard error is the scatter of the estimate over noise
  // realisations (to the accuracy 40 repetitions allow).
  const double phi_f = 0.65, phi_0 = 0.58, tau = 20.0, beta = 0.8;
  const std::vector<double> t = Linspace(0.0, 200.0, 120);
  const int repeats = 40;
  std::vector<double> sum(4, 0.0), sum_sq(4, 0.0), se(4, 0.0);
  for (int r = 0; r < repeats; ++r) {
    const auto phi = Sample(
        t, [&](double x) { return phi_f - (phi_f - phi_0) * std::exp(-std::pow(x / tau, beta)); },
        kNoise, 100 + static_cast<std::uint64_t>(r));
    const FitResult fit = FitStretchedExponential(t, phi, {.starts = 3});
    ASSERT_TRUE(fit.converged) << fit.message;
    for (std::size_t i = 0; i < 4; ++i) {
      sum[i] += fit.parameters[i].value;
      sum_sq[i] += fit.parameters[i].value * fit.parameters[i].value;
      se[i] += fit.parameters[i].standard_error / repeats;
    }
  }
  for (std::size_t i = 0; i < 4; ++i) {
    const double mean = sum[i] / repeats;
    const double scatter = std::sqrt((sum_sq[i] - repeats * mean * mean) / (repeats - 1));
    EXPECT_NEAR(scatter / se[i], 1.0, 0.35) << "parameter " << i;
  }
}

TEST(FitLogLinear, RecoversSlopePerDecade) {
  const double a = 0.60, k = 0.012;
  // Includes t = 0, which log10 cannot take: it is left out of the fit.
  std::vector<double> t = Logspace(1.0, 1e4, 200);
  t.insert(t.begin(), 0.0);
  const auto phi = Sample(
      t, [&](double x) { return x > 0 ? a + k * std::log10(x) : 0.5; }, kNoise, 41);
  const FitResult fit = FitLogLinear(t, phi);
  EXPECT_EQ(fit.law, CompactionLaw::kLogLinear);
  ExpectRecovers(fit, {a, k});
  EXPECT_EQ(fit.points, 200u);
  EXPECT_EQ(fit.t_min, 1.0);
}

TEST(FitLogLinear, WindowSelectsTheLogarithmicStage) {
  // A fast first stage followed by a logarithmic one; fit only the second.
  std::vector<double> t = Logspace(0.01, 1e4, 300);
  const auto phi = Sample(
      t, [](double x) { return 0.60 + 0.01 * std::log10(1.0 + x) - 0.05 * std::exp(-x / 0.1); },
      kNoise, 42);
  const FitResult fit = FitLogLinear(t, phi, {.t_min = 100.0});
  ASSERT_TRUE(fit.converged) << fit.message;
  EXPECT_GE(fit.t_min, 100.0);
  EXPECT_LE(fit.t_max, 1e4 * (1 + 1e-12));
  EXPECT_NEAR(fit.parameters[1].value, 0.01, 4 * fit.parameters[1].standard_error + 1e-4);
}

TEST(FitAllLaws, BestIsTheLowestAicAmongConverged) {
  const std::vector<double> t = Logspace(0.1, 1e4, 250);
  const auto phi = Sample(
      t, [](double x) { return 0.65 - 0.08 * std::exp(-std::pow(x / 30.0, 0.5)); }, kNoise, 51);
  const FitReport report = FitAllLaws(t, phi);
  ASSERT_EQ(report.fits.size(), 4u);
  EXPECT_EQ(report.fits[0].law, CompactionLaw::kMehta);
  EXPECT_EQ(report.fits[1].law, CompactionLaw::kKnight);
  EXPECT_EQ(report.fits[2].law, CompactionLaw::kStretchedExponential);
  EXPECT_EQ(report.fits[3].law, CompactionLaw::kLogLinear);
  std::string best;
  double best_aic = std::numeric_limits<double>::infinity();
  for (const FitResult& f : report.fits) {
    EXPECT_EQ(f.converged, f.message.empty()) << LawName(f.law) << ": " << f.message;
    if (f.converged && f.aic < best_aic) {
      best_aic = f.aic;
      best = LawName(f.law);
    }
  }
  EXPECT_EQ(report.best, best);
  // The generating law fits to the noise, so nothing beats it by much.
  ASSERT_TRUE(report.fits[2].converged) << report.fits[2].message;
  EXPECT_LE(report.fits[2].aic, best_aic + 10.0);
}

TEST(Evaluate, ReproducesTheFittedCurve) {
  const std::vector<double> t = Logspace(0.1, 1e3, 100);
  const auto phi = Sample(
      t, [](double x) { return 0.64 - 0.06 / (1.0 + 0.8 * std::log1p(x / 1.5)); }, kNoise, 61);
  const FitReport report = FitAllLaws(t, phi);
  for (const FitResult& f : report.fits) {
    if (!f.converged) continue;
    double rss = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) rss += std::pow(Evaluate(f, t[i]) - phi[i], 2);
    EXPECT_NEAR(std::sqrt(rss / static_cast<double>(t.size())), f.rmse, 1e-12) << LawName(f.law);
  }
  FitResult log_linear;
  log_linear.law = CompactionLaw::kLogLinear;
  log_linear.parameters.resize(2);
  log_linear.parameters[0].value = 0.6;
  log_linear.parameters[1].value = 0.01;
  EXPECT_DOUBLE_EQ(Evaluate(log_linear, 100.0), 0.62);
  EXPECT_TRUE(std::isnan(Evaluate(log_linear, 0.0)));
  EXPECT_TRUE(std::isnan(Evaluate(FitResult{}, 1.0)));  // no parameters
}

void ExpectNoFit(const FitReport& report, const std::string& why) {
  EXPECT_TRUE(report.best.empty());
  for (const FitResult& f : report.fits) {
    EXPECT_FALSE(f.converged) << LawName(f.law);
    EXPECT_NE(f.message.find(why), std::string::npos) << LawName(f.law) << ": " << f.message;
    // Nothing was fitted, so there are no scores: never a perfect-looking 0.
    EXPECT_TRUE(std::isnan(f.rmse) && std::isnan(f.r_squared) && std::isnan(f.aic))
        << LawName(f.law) << ": rmse " << f.rmse << ", R^2 " << f.r_squared << ", AIC " << f.aic;
  }
}

TEST(NotConverged, ThreeNoisyPoints) {
  const std::vector<double> t = {1.0, 2.0, 3.0};
  ExpectNoFit(FitAllLaws(t, Sample(
                                t, [](double) { return 0.6; }, 0.01, 71)),
              "too few points");
}

TEST(NotConverged, ConstantCurve) {
  const std::vector<double> t = Linspace(0.0, 100.0, 50);
  ExpectNoFit(FitAllLaws(t, std::vector<double>(t.size(), 0.62)), "constant");
}

TEST(NotConverged, NanInput) {
  const std::vector<double> t = Linspace(0.0, 100.0, 50);
  auto phi = Sample(
      t, [](double x) { return 0.6 + 0.0001 * x; }, kNoise, 72);
  phi[17] = std::numeric_limits<double>::quiet_NaN();
  ExpectNoFit(FitAllLaws(t, phi), "phi[17] is not finite");
  phi[17] = 0.6;
  auto bad_t = t;
  bad_t[3] = std::numeric_limits<double>::infinity();
  ExpectNoFit(FitAllLaws(bad_t, phi), "t[3] is not finite");
}

TEST(NotConverged, MismatchedLengthsEmptyWindowAndNoStarts) {
  const std::vector<double> t = Linspace(0.0, 100.0, 50);
  const auto phi = Sample(
      t, [](double x) { return 0.6 + 0.0001 * x; }, kNoise, 73);
  ExpectNoFit(FitAllLaws(t, std::vector<double>(phi.begin(), phi.end() - 1)), "differ in length");
  ExpectNoFit(FitAllLaws(t, phi, {.t_min = 200.0, .t_max = 300.0}), "too few points");
  ExpectNoFit(FitAllLaws(t, phi, {.t_min = 5.0, .t_max = 1.0}), "empty window");
  ExpectNoFit(FitAllLaws(t, phi, {.starts = 0}), "starts");
}

TEST(NotConverged, NegativeTimesForLawsOfElapsedTime) {
  const std::vector<double> t = Linspace(-10.0, 100.0, 50);
  const auto phi = Sample(
      t, [](double x) { return 0.6 + 0.0001 * x; }, kNoise, 74);
  // The default window (t_min = 0) leaves negative times out; ask for them.
  const FitOptions all = {.t_min = -std::numeric_limits<double>::infinity()};
  EXPECT_NE(FitKnight(t, phi, all).message.find("t must be >= 0"), std::string::npos);
  EXPECT_NE(FitStretchedExponential(t, phi, all).message.find("t must be >= 0"), std::string::npos);
  EXPECT_NE(FitMehta(t, phi, all).message.find("t must be >= 0"), std::string::npos);
}

TEST(NotConverged, PureNoiseIsNotACompactionCurve) {
  // Many points of noise around a constant: the saturating laws have nothing
  // to resolve, so some parameter must be pinned or unidentifiable.
  const std::vector<double> t = Linspace(0.0, 100.0, 200);
  for (std::uint64_t seed : {81u, 82u, 83u}) {
    const auto phi = Sample(
        t, [](double) { return 0.6; }, kNoise, seed);
    for (const FitResult& f :
         {FitMehta(t, phi), FitKnight(t, phi), FitStretchedExponential(t, phi)}) {
      EXPECT_FALSE(f.converged) << LawName(f.law) << " seed " << seed;
      EXPECT_FALSE(f.message.empty());
    }
  }
}

// A curve that is log-linear over its window, as the short stage IV of the
// study's jobs: Knight's law can follow it only as B -> 0 with dphi_inf B
// fixed, so it creeps along that valley and no start converges within its
// evaluations. The fit must then show the lowest point it reached, flagged
// not converged and saying so, never a blank failure or a converged fit.
TEST(NotConverged, ADegenerateLawShowsTheLowestPointReached) {
  const std::vector<double> t = Linspace(0.012, 0.2, 95);
  const auto phi = Sample(
      t, [](double x) { return 0.565 + 0.0005 * std::log10(x); }, 2e-5, 91);
  const FitResult knight = FitKnight(t, phi);
  EXPECT_FALSE(knight.converged);
  EXPECT_NE(knight.message.find("no start converged within 1600 evaluations"), std::string::npos)
      << knight.message;
  EXPECT_NE(knight.message.find("the lowest point reached is shown"), std::string::npos);
  ASSERT_EQ(knight.parameters.size(), 4u);
  for (const FitParameter& p : knight.parameters) {
    EXPECT_TRUE(std::isfinite(p.value)) << p.name;
    EXPECT_LE(p.lower, p.value) << p.name;
    EXPECT_GE(p.upper, p.value) << p.name;
  }
  // It follows the curve as well as the log-linear law does, nearly.
  EXPECT_TRUE(std::isfinite(knight.rmse) && std::isfinite(knight.r_squared));
  const FitResult log_linear = FitLogLinear(t, phi);
  ASSERT_TRUE(log_linear.converged);
  EXPECT_GT(knight.r_squared, log_linear.r_squared - 0.05);
  EXPECT_FALSE(FitAllLaws(t, phi).best == "knight");
}

TEST(LawName, Names) {
  EXPECT_EQ(LawName(CompactionLaw::kMehta), "mehta");
  EXPECT_EQ(LawName(CompactionLaw::kKnight), "knight");
  EXPECT_EQ(LawName(CompactionLaw::kStretchedExponential), "stretched_exponential");
  EXPECT_EQ(LawName(CompactionLaw::kLogLinear), "log_linear");
}

}  // namespace
}  // namespace gyrocomp::core::analysis
