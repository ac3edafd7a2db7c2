#include "gradation_conversion.h"

#include <sstream>
#include <string>
#include <utility>

#include "gyrocomp/core/gradation_validation.h"

namespace gyrocomp::server {
namespace {

constexpr double kMillimetre = 1e-3;  // m

std::string Num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

void GradationFromProto(const v1::GyratoryScene& scene, core::GyratorySpec& spec) {
  if (!scene.has_gradation()) return;
  core::Gradation g;
  for (const v1::Sieve& s : scene.gradation().sieves()) {
    g.sieves.push_back({s.size_mm() * kMillimetre, s.percent_passing()});
  }
  g.cut = scene.gradation().cut_mm() * kMillimetre;
  // An invalid gradation leaves d at its default, so that the fields in d
  // are shown against a sensible scale while its own errors are reported.
  if (core::ValidateGradation(g).empty()) {
    spec.mean_diameter = core::SimulatedSizes(g).sauter_diameter;
    spec.size_spread = 0.0;
  }
  spec.gradation = std::move(g);
}

void AddGradationFieldDisplays(core::FieldDisplays& displays) {
  displays["gradation.cut"] = {"cut_mm", 1.0 / kMillimetre, "mm"};
  displays["gradation.sieves.size"] = {"size_mm", 1.0 / kMillimetre, "mm"};
}

std::vector<core::Violation> GradationSceneViolations(const v1::GyratoryScene& scene) {
  std::vector<core::Violation> out;
  if (!scene.has_gradation()) return out;
  const std::string why =
      "unset with gyratory.gradation (the gradation sets the sizes; d is its "
      "Sauter mean)";
  if (scene.has_mean_diameter_mm()) {
    out.push_back({"gyratory.mean_diameter_mm", Num(scene.mean_diameter_mm()), why});
  }
  if (scene.has_size_spread()) {
    out.push_back({"gyratory.size_spread", Num(scene.size_spread()), why});
  }
  return out;
}

void FinesToProto(const core::GyratoryResult& result, v1::GyratoryResult* out) {
  if (!result.fines_volume_fraction) return;
  const double f = *result.fines_volume_fraction;
  v1::FinesInMastic* fines = out->mutable_fines();
  fines->set_aggregate_fraction(f);
  fines->set_per_simulated_volume(f / (1.0 - f));
  if (!result.samples.empty()) {
    fines->set_specimen_fraction(result.samples.back().solid_fraction * f / (1.0 - f));
  }
}

}  // namespace gyrocomp::server
