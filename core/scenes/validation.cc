#include "gyrocomp/core/validation.h"

#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>

#include "gyrocomp/core/gyratory_fields.h"

#include "gyrocomp/core/gradation_validation.h"

namespace gyrocomp::core {
namespace {

std::string Num(double v) { return ViolationNumber(v); }

std::string Vec(const Vec3& v) { return "[" + Num(v.x) + ", " + Num(v.y) + ", " + Num(v.z) + "]"; }

// Collects violations under a field prefix.
class Checker {
 public:
  explicit Checker(std::vector<Violation>& out) : out_(out) {}

  void Add(const std::string& field, const std::string& value, const std::string& allowed) {
    out_.push_back({field, value, allowed});
  }
  // lo < v <= hi (open below) or lo <= v <= hi (closed).
  void Range(const std::string& field, double v, double lo, double hi, bool open_low,
             const std::string& allowed) {
    const bool ok = std::isfinite(v) && (open_low ? v > lo : v >= lo) && v <= hi;
    if (!ok) Add(field, Num(v), allowed);
  }
  void Finite(const std::string& field, const Vec3& v) {
    if (!IsFinite(v)) Add(field, Vec(v), "finite numbers");
  }
  void NonZero(const std::string& field, const Vec3& v) {
    if (!IsFinite(v) || SquaredNorm(v) == 0.0) Add(field, Vec(v), "a finite non-zero vector");
  }
  void Index(const std::string& field, int v, std::size_t count, const std::string& what) {
    if (v < 0 || static_cast<std::size_t>(v) >= count) {
      Add(field, std::to_string(v),
          count == 0 ? "an index into " + what + " (none defined)"
                     : "an index into " + what + ": 0 to " + std::to_string(count - 1));
    }
  }

 private:
  std::vector<Violation>& out_;
};

std::string At(const std::string& base, const char* list, std::size_t k) {
  return base + "." + list + "[" + std::to_string(k) + "]";
}

}  // namespace

std::string Violation::ToString() const {
  return field + " = " + value + ": allowed " + allowed;
}

std::string ViolationNumber(double value) {
  std::ostringstream s;
  s.precision(6);
  s << value;
  return s.str();
}

std::string FormatViolations(const std::vector<Violation>& violations) {
  std::string out;
  for (const Violation& v : violations) out += v.ToString() + "\n";
  return out;
}

std::vector<Violation> ValidateFreeScene(const FreeSceneSpec& s, const std::string& p) {
  std::vector<Violation> out;
  Checker c(out);
  // An empty list means one default material.
  const std::size_t nmat = s.materials.empty() ? 1 : s.materials.size();

  for (std::size_t k = 0; k < s.materials.size(); ++k) {
    const Material& m = s.materials[k];
    const std::string f = At(p, "materials", k);
    c.Range(f + ".youngs_modulus", m.youngs_modulus, 1e3, 1e13, true, "> 1e3 and <= 1e13 Pa");
    c.Range(f + ".poisson_ratio", m.poisson_ratio, -1.0, 0.4999, true, "> -1 and < 0.5");
    c.Range(f + ".density", m.density, 0.0, 1e5, true, "> 0 and <= 1e5 kg/m^3");
    c.Range(f + ".friction", m.friction, 0.0, 10.0, false, ">= 0 and <= 10");
    c.Range(f + ".restitution", m.restitution, 0.01, 1.0, false, ">= 0.01 and <= 1");
    c.Range(f + ".rolling_friction", m.rolling_friction, 0.0, 1.0, false, ">= 0 and <= 1");
  }

  std::size_t total = s.particles.size();
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    const ParticleSpec& q = s.particles[k];
    const std::string f = At(p, "particles", k);
    c.Range(f + ".radius", q.radius, 0.0, 10.0, true, "> 0 and <= 10 m");
    c.Index(f + ".material", q.material, nmat, "materials");
    c.Finite(f + ".position", q.position);
    c.Finite(f + ".velocity", q.velocity);
    c.Finite(f + ".angular_velocity", q.angular_velocity);
  }
  if (s.random_fill) {
    const RandomFillSpec& r = *s.random_fill;
    const std::string f = p + ".random_fill";
    c.Range(f + ".count", r.count, 1, 10'000'000, false, ">= 1 and <= 10000000");
    c.Range(f + ".radius_min", r.radius_min, 0.0, 10.0, true, "> 0 and <= 10 m");
    if (!(r.radius_max >= r.radius_min)) {
      c.Add(f + ".radius_max", Num(r.radius_max), ">= radius_min (" + Num(r.radius_min) + ")");
    }
    c.Index(f + ".material", r.material, nmat, "materials");
    const Vec3 size = r.box_max - r.box_min;
    const double need = 2.0 * r.radius_max;
    if (!IsFinite(size) || size.x <= need || size.y <= need || size.z <= need) {
      c.Add(f + ".box_max", Vec(r.box_max),
            "greater than box_min + 2 radius_max on every axis (box_min " + Vec(r.box_min) + ")");
    }
    if (r.count > 0) total += static_cast<std::size_t>(r.count);
  }
  if (total == 0) c.Add(p + ".particles", "[]", "at least one particle, or a random_fill");

  for (std::size_t k = 0; k < s.planes.size(); ++k) {
    const PlaneSpec& w = s.planes[k];
    const std::string f = At(p, "planes", k);
    c.Finite(f + ".point", w.point);
    c.NonZero(f + ".normal", w.normal);
    c.Finite(f + ".velocity", w.velocity);
    c.Index(f + ".material", w.material, nmat, "materials");
    if (w.friction >= 0.0 || !std::isfinite(w.friction)) {
      c.Range(f + ".friction", w.friction, 0.0, 10.0, false, ">= 0 and <= 10 (unset: the material's)");
    }
    c.Range(f + ".target_pressure", w.target_pressure, 0.0, 1e10, false, ">= 0 and <= 1e10 Pa");
    if (w.target_pressure > 0.0) {
      if (SquaredNorm(w.velocity) > 0.0) {
        c.Add(f + ".velocity", Vec(w.velocity),
              "zero for a stress-controlled plane (the servo sets its motion)");
      }
      c.Range(f + ".area", w.area, 0.0, 1e6, true, "> 0 m^2 for a stress-controlled plane");
      c.Range(f + ".mass", w.mass, 0.0, 1e9, true, "> 0 kg for a stress-controlled plane");
      c.Range(f + ".damping_ratio", w.damping_ratio, 0.0, 100.0, false, ">= 0 and <= 100");
    }
  }
  for (std::size_t k = 0; k < s.cylinders.size(); ++k) {
    const CylinderSpec& w = s.cylinders[k];
    const std::string f = At(p, "cylinders", k);
    c.Finite(f + ".center", w.center);
    c.NonZero(f + ".axis", w.axis);
    c.Range(f + ".radius", w.radius, 0.0, 1e3, true, "> 0 and <= 1000 m");
    c.Finite(f + ".angular_velocity", w.angular_velocity);
    c.Index(f + ".material", w.material, nmat, "materials");
    if (w.friction >= 0.0 || !std::isfinite(w.friction)) {
      c.Range(f + ".friction", w.friction, 0.0, 10.0, false, ">= 0 and <= 10 (unset: the material's)");
    }
  }

  c.Finite(p + ".gravity", s.gravity);
  c.Range(p + ".duration", s.duration, 0.0, 1e4, true, "> 0 and <= 1e4 s");
  c.Range(p + ".time_step", s.time_step, 0.0, 1e-2, false, ">= 0 (0: automatic) and <= 0.01 s");
  c.Range(p + ".rayleigh_fraction", s.rayleigh_fraction, 0.0, 1.0, true, "> 0 and <= 1");
  c.Range(p + ".impact_speed", s.impact_speed, 0.0, 1e4, false, ">= 0 (0: automatic) and <= 1e4 m/s");
  c.Range(p + ".skin", s.skin, 0.0, 10.0, false, ">= 0 (0: automatic) and <= 10 m");
  c.Range(p + ".threads", s.threads, 1, 64, false, ">= 1 and <= 64");

  const LubricationParams& l = s.lubrication;
  c.Range(p + ".lubrication.viscosity", l.viscosity, 0.0, 1e3, false, ">= 0 and <= 1000 Pa s");
  if (l.viscosity > 0.0) {
    c.Range(p + ".lubrication.cutoff_min", l.cutoff_min, 0.0, 10.0, true, "> 0 and <= 10 m");
    if (!(l.cutoff_max > l.cutoff_min) || !std::isfinite(l.cutoff_max)) {
      c.Add(p + ".lubrication.cutoff_max", Num(l.cutoff_max),
            "> cutoff_min (" + Num(l.cutoff_min) + ") m");
    }
  }

  const GuardConfig& g = s.guards;
  c.Range(p + ".guards.check_interval", g.check_interval, 1, 1'000'000, false, ">= 1 and <= 1000000");
  c.Range(p + ".guards.max_overlap_ratio", g.max_overlap_ratio, 0.0, 1.0, true, "> 0 and <= 1");
  c.Range(p + ".guards.energy_growth_fraction", g.energy_growth_fraction, 0.0, 1e6, false,
          ">= 0 (0: off) and <= 1e6");
  c.Range(p + ".guards.kinetic_energy_limit", g.kinetic_energy_limit, 0.0, 1e12, false,
          ">= 0 (0: off) J");
  if (g.domain_check) {
    const Vec3 size = g.domain_max - g.domain_min;
    if (!IsFinite(size) || size.x <= 0 || size.y <= 0 || size.z <= 0) {
      c.Add(p + ".guards.domain_max", Vec(g.domain_max),
            "greater than domain_min " + Vec(g.domain_min) + " on every axis");
    }
  }

  const OutputSpec& o = s.output;
  for (std::size_t k = 0; k < o.trajectory_particles.size(); ++k) {
    const std::int64_t id = o.trajectory_particles[k];
    if (id < 0 || static_cast<std::size_t>(id) >= total) {
      c.Add(p + ".output.trajectory_particles[" + std::to_string(k) + "]", std::to_string(id),
            total == 0 ? "a particle id (no particles defined)"
                       : "a particle id: 0 to " + std::to_string(total - 1));
    }
  }
  c.Range(p + ".output.trajectory_interval", o.trajectory_interval, 0.0, 1e4, false,
          ">= 0 (0: first and last state only) s");
  if (o.trajectory_interval > 0.0 && s.duration > 0.0 && !o.trajectory_particles.empty()) {
    const double samples = s.duration / o.trajectory_interval *
                           static_cast<double>(o.trajectory_particles.size());
    if (samples > 1e7) {
      c.Add(p + ".output.trajectory_interval", Num(o.trajectory_interval),
            ">= duration x particles / 1e7 (" +
                Num(s.duration * static_cast<double>(o.trajectory_particles.size()) / 1e7) +
                " s): at most 10 million trajectory samples");
    }
  }
  if (o.snapshot_times.size() > static_cast<std::size_t>(kMaxSnapshots)) {
    c.Add(p + ".output.snapshot_times", std::to_string(o.snapshot_times.size()) + " times",
          "at most " + std::to_string(kMaxSnapshots));
  }
  for (std::size_t k = 0; k < o.snapshot_times.size(); ++k) {
    c.Range(p + ".output.snapshot_times[" + std::to_string(k) + "]", o.snapshot_times[k], 0.0,
            1e5, false, ">= 0 and <= 1e5 s");
  }
  c.Range(p + ".output.snapshot_interval", o.snapshot_interval, 0.0, 1e4, false,
          ">= 0 and <= 1e4 s (0: none)");
  if (o.snapshot_interval > 0.0 && s.duration / o.snapshot_interval > kMaxSnapshots) {
    c.Add(p + ".output.snapshot_interval", Num(o.snapshot_interval),
          ">= duration / " + std::to_string(kMaxSnapshots) + " (" +
              Num(s.duration / kMaxSnapshots) + " s): at most " + std::to_string(kMaxSnapshots) +
              " snapshots");
  }
  return out;
}

}  // namespace gyrocomp::core

namespace gyrocomp::core {
namespace {

// Range checks that speak the caller's field names and units.
class DisplayChecker {
 public:
  DisplayChecker(std::vector<Violation>& out, const std::string& prefix,
                 const FieldDisplays& display)
      : out_(out), prefix_(prefix), display_(display) {}

  // lo < v (or lo <= v) and v <= hi, in SI with `unit`.
  void Range(const std::string& field, double v, double lo, double hi, bool open_low,
             const std::string& unit, const std::string& extra = "") {
    const bool ok = std::isfinite(v) && (open_low ? v > lo : v >= lo) && v <= hi;
    if (ok) return;
    Add(field, v, (open_low ? "> " : ">= ") + Show(field, lo) + " and <= " + Show(field, hi),
        unit, extra);
  }
  void Add(const std::string& field, double v, const std::string& range, const std::string& unit,
           const std::string& extra = "") {
    const auto it = display_.find(field);
    const std::string shown_unit = it != display_.end() ? it->second.unit : unit;
    std::string allowed = range + (shown_unit.empty() ? "" : " " + shown_unit);
    if (!extra.empty()) allowed += " (" + extra + ")";
    out_.push_back({Name(field), Num(Scaled(field, v)), allowed});
  }
  std::string Show(const std::string& field, double si) const { return Num(Scaled(field, si)); }
  std::string ShownName(const std::string& field) const {
    const auto it = display_.find(field);
    return it != display_.end() ? it->second.name : field;
  }

 private:
  double Scaled(const std::string& field, double v) const {
    const auto it = display_.find(field);
    return it != display_.end() ? v * it->second.scale : v;
  }
  std::string Name(const std::string& field) const {
    const auto it = display_.find(field);
    return prefix_ + "." + (it != display_.end() ? it->second.name : field);
  }

  std::vector<Violation>& out_;
  const std::string& prefix_;
  const FieldDisplays& display_;
};

// The rules of core's field table from `first` to `last`, in its order.
void CheckRules(DisplayChecker& c, const GyratorySpec& s, const char* first, const char* last) {
  const std::span<const GyratoryFieldRule> rules = GyratoryFieldRules();
  const GyratoryFieldRule* begin = FindGyratoryFieldRule(first);
  const GyratoryFieldRule* end = FindGyratoryFieldRule(last);
  if (begin == nullptr || end == nullptr || end < begin) {
    throw std::logic_error(std::string("no rules from ") + first + " to " + last);
  }
  for (const GyratoryFieldRule* rule = begin; rule <= end && rule < rules.data() + rules.size();
       ++rule) {
    if (rule->applies != nullptr && !rule->applies(s)) continue;
    c.Range(rule->name, rule->value(s), rule->lo_of ? rule->lo_of(s) : rule->lo,
            rule->hi_of ? rule->hi_of(s) : rule->hi, rule->open_low, rule->unit, rule->note);
  }
}

}  // namespace

std::vector<Violation> ValidateGyratory(const GyratorySpec& s, const std::string& p,
                                       const FieldDisplays& display) {
  std::vector<Violation> out;
  DisplayChecker c(out, p, display);
  // The plain ranges are core's field table (gyratory_fields.h), checked
  // in its order; the checks between them tie fields together.
  CheckRules(c, s, "mean_diameter", "size_spread");
  const Material& m = s.material;
  c.Range("material.youngs_modulus", m.youngs_modulus, 1e5, 1e13, false, "Pa");
  c.Range("material.poisson_ratio", m.poisson_ratio, -0.9999, 0.4999, false, "");
  c.Range("material.density", m.density, 1.0, 1e5, false, "kg/m^3");
  c.Range("material.friction", m.friction, 0.0, 10.0, false, "");
  c.Range("material.restitution", m.restitution, 0.01, 1.0, false, "");
  c.Range("material.rolling_friction", m.rolling_friction, 0.0, 1.0, false, "");
  CheckRules(c, s, "wall_friction", "mold_diameter");
  AppendGradationViolations(s, p, display, out);
  CheckRules(c, s, "tilt", "lubrication.viscosity");

  const LubricationParams& l = s.lubrication;
  if (l.cutoff_min != 0.0 || l.cutoff_max != 0.0) {
    c.Range("lubrication.cutoff_min", l.cutoff_min, 0.0, 10.0 * s.mean_diameter, true, "m");
    if (!(l.cutoff_max > l.cutoff_min) || !std::isfinite(l.cutoff_max)) {
      c.Add("lubrication.cutoff_max", l.cutoff_max,
            "> " + c.ShownName("lubrication.cutoff_min") + " (" +
                c.Show("lubrication.cutoff_min", l.cutoff_min) + ")",
            "m");
    }
  }

  CheckRules(c, s, "rayleigh_fraction", "target_solid_fraction");
  if (s.duration <= 0.0 && s.gyrations <= 0.0 && s.target_solid_fraction <= 0.0) {
    c.Add("duration", s.duration, "> 0", "s",
          "set at least one of duration, gyrations, target_solid_fraction");
  }

  CheckRules(c, s, "settle_energy_ratio", "samples_per_decade");
  const double sample_interval =
      s.sample_interval > 0.0 ? s.sample_interval
                              : (s.gyration_speed > 0.0 ? 0.01 / s.gyration_speed : 1.0);
  const double horizon =
      s.duration > 0.0 ? s.duration
                       : (s.gyrations > 0.0 && s.gyration_speed > 0.0 ? s.gyrations / s.gyration_speed
                                                                       : 0.0);
  if (horizon > 0.0 && horizon / sample_interval > 1e6) {
    c.Add("sample_interval", s.sample_interval, ">= " + c.Show("sample_interval", horizon / 1e6),
          "s", "at most a million samples");
  }
  for (std::size_t k = 0; k < s.histogram_times.size(); ++k) {
    c.Range("histogram_times[" + std::to_string(k) + "]", s.histogram_times[k], 0.0, 1e5, false,
            "s");
  }
  CheckRules(c, s, "histogram_bins", "histogram_bins");
  if (s.snapshot_times.size() > static_cast<std::size_t>(kMaxSnapshots)) {
    c.Add("snapshot_times", static_cast<double>(s.snapshot_times.size()),
          "at most " + std::to_string(kMaxSnapshots) + " times", "");
  }
  for (std::size_t k = 0; k < s.snapshot_times.size(); ++k) {
    c.Range("snapshot_times[" + std::to_string(k) + "]", s.snapshot_times[k], 0.0, 1e5, false,
            "s");
  }
  CheckRules(c, s, "snapshot_interval", "snapshot_interval");
  if (s.snapshot_interval > 0.0 && horizon / s.snapshot_interval > kMaxSnapshots) {
    c.Add("snapshot_interval", s.snapshot_interval,
          ">= " + c.Show("snapshot_interval", horizon / kMaxSnapshots), "s",
          "at most " + std::to_string(kMaxSnapshots) + " snapshots");
  }

  const GuardConfig& g = s.guards;
  c.Range("guards.check_interval", g.check_interval, 1.0, 1e6, false, "");
  c.Range("guards.max_overlap_ratio", g.max_overlap_ratio, 0.0, 1.0, true, "");
  c.Range("guards.energy_growth_fraction", g.energy_growth_fraction, 0.0, 1e6, false, "", "0: off");
  c.Range("guards.kinetic_energy_limit", g.kinetic_energy_limit, 0.0, 1e12, false, "J",
          "0: automatic");
  return out;
}

}  // namespace gyrocomp::core
