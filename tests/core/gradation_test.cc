// A gradation as the fill's size distribution: the interpolation between
// sieves, the volume fractions the drawn diameters reproduce, the fines
// below the cut, and the validation messages.
#include "gyrocomp/core/gradation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gyrocomp/core/gradation_validation.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/random.h"

namespace gyrocomp::core::testing {
namespace {

constexpr double kMm = 1e-3;

// A 12.5 mm nominal maximum size blend (docs/examples/superpave_12_5.json).
Gradation Blend(double cut_mm) {
  Gradation g;
  g.sieves = {
      {19.0 * kMm, 100}, {12.5 * kMm, 95}, {9.5 * kMm, 89}, {4.75 * kMm, 63}, {2.36 * kMm, 39}};
  g.cut = cut_mm * kMm;
  return g;
}

TEST(Gradation, PassingIsLinearInLogSizeBetweenSieves) {
  const Gradation g = Blend(2.36);
  EXPECT_DOUBLE_EQ(PercentPassing(g, 25.0 * kMm), 100.0);
  EXPECT_DOUBLE_EQ(PercentPassing(g, 9.5 * kMm), 89.0);
  // The geometric mean of two sieves lies half-way in log d.
  EXPECT_NEAR(PercentPassing(g, std::sqrt(4.75 * 9.5) * kMm), 0.5 * (63.0 + 89.0), 1e-9);
  EXPECT_DOUBLE_EQ(PercentPassing(g, 1.0 * kMm), 39.0);
}

TEST(Gradation, ClassesCarryTheRetainedVolumeAboveTheCut) {
  const SizeDistribution d = SimulatedSizes(Blend(2.36));
  EXPECT_DOUBLE_EQ(d.fines_fraction, 0.39);
  ASSERT_EQ(d.classes.size(), 4u);
  const double coarse = 61.0;
  EXPECT_NEAR(d.classes[0].volume_fraction, 5.0 / coarse, 1e-12);
  EXPECT_NEAR(d.classes[1].volume_fraction, 6.0 / coarse, 1e-12);
  EXPECT_NEAR(d.classes[2].volume_fraction, 26.0 / coarse, 1e-12);
  EXPECT_NEAR(d.classes[3].volume_fraction, 24.0 / coarse, 1e-12);
  double numbers = 0.0;
  for (const SizeClass& c : d.classes) numbers += c.number_fraction;
  EXPECT_NEAR(numbers, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(d.min_diameter, 2.36 * kMm);
  EXPECT_DOUBLE_EQ(d.max_diameter, 19.0 * kMm);
  EXPECT_GT(d.sauter_diameter, d.min_diameter);
  EXPECT_LT(d.sauter_diameter, d.max_diameter);

  // A cut inside an interval keeps its upper part only.
  const SizeDistribution mid = SimulatedSizes(Blend(6.0));
  EXPECT_NEAR(mid.fines_fraction, PercentPassing(Blend(6.0), 6.0 * kMm) / 100.0, 1e-15);
  EXPECT_DOUBLE_EQ(mid.classes.back().lower, 6.0 * kMm);
}

// The drawn spheres' volume between each pair of sieves, as a share of their
// total, against the gradation's, for a large sample. With 10^6 draws the
// rarest class (12.5-19 mm, 0.2% of the spheres, 8% of the volume) holds
// ~2000 spheres: its share has a standard error near 2e-3, so 0.01 is about
// 5 standard errors and a wrong weighting (by number, or d^3 missing) fails
// by far more.
TEST(Gradation, DrawnDiametersReproduceTheVolumeFractions) {
  const Gradation g = Blend(2.36);
  const SizeDistribution d = SimulatedSizes(g);
  Random rng(7);
  const int n = 1'000'000;
  const std::vector<double> edges = {19.0, 12.5, 9.5, 4.75, 2.36};
  std::vector<double> volume(edges.size() - 1, 0.0);
  std::vector<double> lower_half(edges.size() - 1, 0.0);  // below the class's geometric mean
  double total = 0.0;
  for (int k = 0; k < n; ++k) {
    const double dm = DrawDiameter(d, rng) / kMm;
    ASSERT_GE(dm, 2.36 - 1e-12);
    ASSERT_LE(dm, 19.0 + 1e-12);
    const double v = dm * dm * dm;
    total += v;
    for (std::size_t c = 0; c + 1 < edges.size(); ++c) {
      if (dm <= edges[c] && dm >= edges[c + 1]) {
        volume[c] += v;
        if (dm < std::sqrt(edges[c] * edges[c + 1])) lower_half[c] += v;
        break;
      }
    }
  }
  for (std::size_t c = 0; c < volume.size(); ++c) {
    const double expected =
        (PercentPassing(g, edges[c] * kMm) - PercentPassing(g, edges[c + 1] * kMm)) / 61.0;
    EXPECT_NEAR(volume[c] / total, expected, 0.01) << edges[c] << "-" << edges[c + 1] << " mm";
    // Uniform in ln d: half of a class's volume lies below its geometric mean.
    EXPECT_NEAR(lower_half[c] / volume[c], 0.5, 0.03) << edges[c] << "-" << edges[c + 1] << " mm";
  }
}

TEST(Gradation, DrawsAreDeterministicForASeed) {
  const SizeDistribution d = SimulatedSizes(Blend(4.75));
  Random a(3), b(3), c(4);
  bool differs = false;
  for (int k = 0; k < 1000; ++k) {
    const double x = DrawDiameter(d, a);
    EXPECT_EQ(x, DrawDiameter(d, b));
    differs = differs || x != DrawDiameter(d, c);
  }
  EXPECT_TRUE(differs);
}

std::vector<std::string> Messages(const Gradation& g) {
  std::vector<std::string> out;
  for (const Violation& v : ValidateGradation(g)) out.push_back(v.ToString());
  return out;
}

bool Has(const std::vector<std::string>& messages, const std::string& text) {
  return std::any_of(messages.begin(), messages.end(),
                     [&](const std::string& m) { return m.find(text) != std::string::npos; });
}

TEST(GradationValidation, TheBlendPasses) { EXPECT_TRUE(ValidateGradation(Blend(2.36)).empty()); }

TEST(GradationValidation, NamesTheFieldAndTheRange) {
  FieldDisplays mm{{"gradation.cut", {"cut_mm", 1e3, "mm"}},
                   {"gradation.sieves.size", {"size_mm", 1e3, "mm"}}};
  Gradation g = Blend(2.36);
  g.sieves[2].percent_passing = 120;
  std::vector<std::string> m;
  for (const Violation& v : ValidateGradation(g, "gyratory.gradation", mm))
    m.push_back(v.ToString());
  EXPECT_TRUE(Has(m, "gyratory.gradation.sieves[2].percent_passing = 120: allowed >= 0 and <= 100"))
      << ::testing::PrintToString(m);

  g = Blend(2.36);
  g.sieves[3].percent_passing = 90;  // more than the coarser sieve above it
  EXPECT_TRUE(Has(Messages(g),
                  "sieves[3].percent_passing = 90: allowed <= "
                  "gyratory.gradation.sieves[2].percent_passing (89)"));

  g = Blend(2.36);
  g.sieves[1].size = 25 * kMm;  // not decreasing
  EXPECT_TRUE(
      Has(Messages(g), "sieves[1].size = 0.025: allowed < gyratory.gradation.sieves[0].size"));

  g = Blend(2.36);
  g.sieves[0].percent_passing = 98;
  EXPECT_TRUE(Has(Messages(g), "sieves[0].percent_passing = 98: allowed 100"));

  g = Blend(2.36);
  g.sieves.resize(1);
  EXPECT_TRUE(Has(Messages(g), "gyratory.gradation.sieves = 1 sieves: allowed >= 2 and <= 40"));

  for (double cut_mm : {1.0, 19.0, 30.0}) {
    std::vector<std::string> cut;
    for (const Violation& v : ValidateGradation(Blend(cut_mm), "gyratory.gradation", mm)) {
      cut.push_back(v.ToString());
    }
    EXPECT_TRUE(Has(cut, "gyratory.gradation.cut_mm = ")) << cut_mm;
    EXPECT_TRUE(Has(cut, "allowed >= 2.36 and < 19 mm")) << cut_mm;
  }

  g = Blend(2.36);
  g.sieves = {{19 * kMm, 100}, {12.5 * kMm, 100}, {9.5 * kMm, 80}};
  g.cut = 14 * kMm;  // passes 100%: nothing left to simulate
  EXPECT_TRUE(Has(Messages(g), "cut = 0.014: allowed below the top size"));
}

TEST(GradationValidation, TheMoldMustHoldTheTopSize) {
  GyratorySpec s;
  s.gradation = Blend(4.75);
  s.mean_diameter = SimulatedSizes(*s.gradation).sauter_diameter;
  s.size_spread = 0.0;
  s.mold_diameter = 50 * kMm;
  s.duration = 0.1;
  std::vector<Violation> v;
  AppendGradationViolations(s, "gyratory", {}, v);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].field, "gyratory.mold_diameter");
  EXPECT_NE(v[0].allowed.find("4 times the gradation's top size"), std::string::npos);
  s.mold_diameter = 80 * kMm;
  v.clear();
  AppendGradationViolations(s, "gyratory", {}, v);
  EXPECT_TRUE(v.empty());
}

TEST(GradationValidation, AFineCutMayNotAskForMillionsOfSpheres) {
  GyratorySpec s;
  s.gradation = Blend(2.36);
  s.gradation->sieves.push_back({0.075 * kMm, 5});
  s.mold_diameter = 150 * kMm;
  s.fill_height = 115 * kMm;
  s.duration = 0.1;
  std::vector<Violation> v;
  AppendGradationViolations(s, "gyratory", {}, v);
  EXPECT_TRUE(v.empty());          // the preset: ~33,000 spheres
  s.gradation->cut = 0.075 * kMm;  // ~10^9 spheres
  AppendGradationViolations(s, "gyratory", {}, v);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].field, "gyratory.fill_height");
  EXPECT_NE(v[0].allowed.find("at most 2e+06 spheres"), std::string::npos) << v[0].allowed;
}

}  // namespace
}  // namespace gyrocomp::core::testing
