#include "gyrocomp/core/gradation_validation.h"

#include <cmath>
#include <numbers>
#include <sstream>

namespace gyrocomp::core {
namespace {

std::string Num(double v) { return ViolationNumber(v); }

// A length as the caller shows it: its name (after the prefix), scale and unit.
struct Shown {
  std::string name;
  double scale = 1.0;
  std::string unit = "m";
};

Shown Look(const FieldDisplays& display, const std::string& key, const std::string& fallback) {
  const auto it = display.find(key);
  if (it == display.end()) return {fallback, 1.0, "m"};
  return {it->second.name, it->second.scale, it->second.unit};
}

class GradationChecker {
 public:
  GradationChecker(const std::string& prefix, const FieldDisplays& display,
                   std::vector<Violation>& out)
      : prefix_(prefix),
        size_(Look(display, "gradation.sieves.size", "size")),
        cut_(Look(display, "gradation.cut", "cut")),
        out_(out) {}

  void Check(const Gradation& g) {
    const std::size_t before = out_.size();
    const std::size_t n = g.sieves.size();
    if (n < kMinSieves || n > kMaxSieves) {
      Add(prefix_ + ".sieves", std::to_string(n) + " sieves",
          ">= " + std::to_string(kMinSieves) + " and <= " + std::to_string(kMaxSieves) +
              " sieves, largest opening first");
    }
    for (std::size_t k = 0; k < n; ++k) CheckSieve(g, k);
    if (out_.size() == before) CheckCut(g);
  }

 private:
  std::string SieveField(std::size_t k) const {
    return prefix_ + ".sieves[" + std::to_string(k) + "]";
  }
  void Add(const std::string& field, const std::string& value, const std::string& allowed) {
    out_.push_back({field, value, allowed});
  }

  void CheckSieve(const Gradation& g, std::size_t k) {
    const Sieve& s = g.sieves[k];
    const std::string size_field = SieveField(k) + "." + size_.name;
    const std::string pass_field = SieveField(k) + ".percent_passing";
    if (!(std::isfinite(s.size) && s.size > 0.0 && s.size <= kMaxSieveSize)) {
      Add(size_field, Num(s.size * size_.scale),
          "> 0 and <= " + Num(kMaxSieveSize * size_.scale) + " " + size_.unit);
    } else if (k > 0 && !(s.size < g.sieves[k - 1].size)) {
      Add(size_field, Num(s.size * size_.scale),
          "< " + SieveField(k - 1) + "." + size_.name + " (" +
              Num(g.sieves[k - 1].size * size_.scale) + " " + size_.unit +
              "): openings strictly decreasing, largest first");
    }
    if (!(std::isfinite(s.percent_passing) && s.percent_passing >= 0.0 &&
          s.percent_passing <= 100.0)) {
      Add(pass_field, Num(s.percent_passing), ">= 0 and <= 100");
    } else if (k == 0 && s.percent_passing != 100.0) {
      Add(pass_field, Num(s.percent_passing),
          "100 (the first, largest sieve is the top size, which everything passes)");
    } else if (k > 0 && !(s.percent_passing <= g.sieves[k - 1].percent_passing)) {
      Add(pass_field, Num(s.percent_passing),
          "<= " + SieveField(k - 1) + ".percent_passing (" + Num(g.sieves[k - 1].percent_passing) +
              "): a finer sieve cannot pass more");
    }
  }

  void CheckCut(const Gradation& g) {
    const std::string field = prefix_ + "." + cut_.name;
    const double smallest = g.sieves.back().size, largest = g.sieves.front().size;
    const std::string shown = Num(g.cut * cut_.scale);
    if (!(std::isfinite(g.cut) && g.cut >= smallest && g.cut < largest)) {
      Add(field, shown,
          ">= " + Num(smallest * cut_.scale) + " and < " + Num(largest * cut_.scale) + " " +
              cut_.unit + " (from the smallest sieve to below the largest)");
    } else if (!(PercentPassing(g, g.cut) < 100.0)) {
      Add(field, shown,
          "below the top size: the gradation passes 100% at " + shown + " " + cut_.unit +
              ", so nothing would be simulated");
    }
  }

  const std::string& prefix_;
  Shown size_, cut_;
  std::vector<Violation>& out_;
};

}  // namespace

std::vector<Violation> ValidateGradation(const Gradation& gradation, const std::string& prefix,
                                         const FieldDisplays& display) {
  std::vector<Violation> out;
  GradationChecker(prefix, display, out).Check(gradation);
  return out;
}

void AppendGradationViolations(const GyratorySpec& s, const std::string& prefix,
                               const FieldDisplays& display, std::vector<Violation>& out) {
  if (!s.gradation) return;
  const std::vector<Violation> own =
      ValidateGradation(*s.gradation, prefix + ".gradation", display);
  out.insert(out.end(), own.begin(), own.end());
  if (!own.empty()) return;
  // A fine cut multiplies the count (as d^-3): a height that asks for more
  // spheres than a particle_count may is refused before anything is built.
  if (s.fill_height > 0.0) {
    // GyratoryParticleCount's estimate, in double: the int it returns would overflow here.
    constexpr double kExpectedSolidFraction = 0.6;
    const double r = 0.5 * GyratoryMoldDiameter(s);
    const double count = kExpectedSolidFraction * std::numbers::pi * r * r * s.fill_height /
                         SimulatedSizes(*s.gradation).mean_volume;
    if (!(count <= kMaxGradedParticles)) {
      const Shown shown = Look(display, "fill_height", "fill_height");
      out.push_back({prefix + "." + shown.name, Num(s.fill_height * shown.scale),
                     "a height whose graded fill holds at most " + Num(kMaxGradedParticles) +
                         " spheres (this one: " + Num(count) +
                         "; a coarser cut or a lower height)"});
    }
  }
  // The mold must hold the largest stones (as it must 4 of the largest uniform diameters).
  const double top = SimulatedSizes(*s.gradation).max_diameter;
  const double mold = GyratoryMoldDiameter(s);
  if (mold < kMoldOverTopSize * top) {
    const Shown shown = Look(display, "mold_diameter", "mold_diameter");
    out.push_back({prefix + "." + shown.name, Num(mold * shown.scale),
                   ">= " + Num(kMoldOverTopSize * top * shown.scale) + " " + shown.unit + " (" +
                       Num(kMoldOverTopSize) + " times the gradation's top size, " +
                       Num(top * shown.scale) + " " + shown.unit + ")" +
                       (s.mold_diameter == 0.0 ? "; unset, it is 20 d (d: the Sauter mean)" : "")});
  }
}

}  // namespace gyrocomp::core
