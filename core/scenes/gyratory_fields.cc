#include "gyrocomp/core/gyratory_fields.h"

#include <array>
#include <cmath>
#include <cstring>

namespace gyrocomp::core {
namespace {

using S = GyratorySpec;

const std::array kRules = {
    GyratoryFieldRule{"mean_diameter", "m", 1e-5, 0.1, false, "",
                      [](const S& s) { return s.mean_diameter; }},
    GyratoryFieldRule{"size_spread", "", 0.0, 0.5, false, "",
                      [](const S& s) { return s.size_spread; }},
    // Negative (the default) means the material's.
    GyratoryFieldRule{
        "wall_friction", "", 0.0, 10.0, false, "unset: the material's",
        [](const S& s) { return s.wall_friction; },
        [](const S& s) { return s.wall_friction >= 0.0 || !std::isfinite(s.wall_friction); }},
    GyratoryFieldRule{"fill_height", "m", 0.0, 10.0, false, "0: use particle_count",
                      [](const S& s) { return s.fill_height; }},
    GyratoryFieldRule{"particle_count", "", 1.0, 2'000'000.0, false, "",
                      [](const S& s) { return static_cast<double>(s.particle_count); },
                      [](const S& s) { return s.fill_height <= 0.0; }},
    GyratoryFieldRule{"mold_diameter", "m", 0.0, 10.0, false,
                      "at least 4 of the largest diameters; 0: 20 d",
                      [](const S& s) { return s.mold_diameter; },
                      [](const S& s) { return s.mold_diameter != 0.0; },
                      [](const S& s) { return 4.0 * ((1.0 + s.size_spread) * s.mean_diameter); }},
    GyratoryFieldRule{"tilt", "rad", 0.0, 10.0 * kDegree, false, "",
                      [](const S& s) { return s.tilt; }},
    GyratoryFieldRule{"gyration_speed", "rev/s", 1e-3, 100.0, true, "",
                      [](const S& s) { return s.gyration_speed; }},
    GyratoryFieldRule{"pressure", "Pa", 1.0, 1e9, false, "", [](const S& s) { return s.pressure; }},
    GyratoryFieldRule{"lubrication.viscosity", "Pa s", 0.0, 1e3, false, "0: dry",
                      [](const S& s) { return s.lubrication.viscosity; }},
    GyratoryFieldRule{"rayleigh_fraction", "", 0.0, 1.0, true, "",
                      [](const S& s) { return s.rayleigh_fraction; }},
    GyratoryFieldRule{"time_step", "s", 0.0, 1e-3, false, "0: automatic",
                      [](const S& s) { return s.time_step; }},
    GyratoryFieldRule{"stiffness_scale", "", 1e-6, 1.0, false, "1: the material's E",
                      [](const S& s) { return s.stiffness_scale; }},
    GyratoryFieldRule{"skin", "m", 0.0, 0.0, false, "0: automatic",
                      [](const S& s) { return s.skin; }, nullptr, nullptr,
                      [](const S& s) { return 10.0 * s.mean_diameter; }},
    GyratoryFieldRule{"threads", "", 1.0, 64.0, false, "",
                      [](const S& s) { return static_cast<double>(s.threads); }},
    GyratoryFieldRule{"duration", "s", 0.0, 1e5, false, "0: no limit",
                      [](const S& s) { return s.duration; }},
    GyratoryFieldRule{"gyrations", "", 0.0, 1e6, false, "0: no limit",
                      [](const S& s) { return s.gyrations; }},
    GyratoryFieldRule{"target_solid_fraction", "", 0.0, 0.99, false, "0: no target",
                      [](const S& s) { return s.target_solid_fraction; }},
    GyratoryFieldRule{"settle_energy_ratio", "", 0.0, 1.0, true, "",
                      [](const S& s) { return s.settle_energy_ratio; }},
    GyratoryFieldRule{"settle_max_time", "s", 0.0, 100.0, true, "",
                      [](const S& s) { return s.settle_max_time; }},
    GyratoryFieldRule{"tilt_time", "s", 0.0, 100.0, false, "",
                      [](const S& s) { return s.tilt_time; }},
    // Unset: kLoadTimeInertialTimes tau_i (GyratoryLoadTime).
    GyratoryFieldRule{"load_time", "s", 0.0, 100.0, false, "0: the full pressure at once",
                      [](const S& s) { return s.load_time.value_or(0.0); },
                      [](const S& s) { return s.load_time.has_value(); }},
    GyratoryFieldRule{"core_margin", "m", 0.0, 0.0, false, "0: 2 d",
                      [](const S& s) { return s.core_margin; }, nullptr, nullptr,
                      [](const S& s) { return 0.5 * GyratoryMoldDiameter(s); }},
    GyratoryFieldRule{"plate_mass", "kg", 0.0, 1e6, false, "0: the specimen's mass",
                      [](const S& s) { return s.plate_mass; }},
    GyratoryFieldRule{"plate_damping_ratio", "", 0.0, 100.0, false, "",
                      [](const S& s) { return s.plate_damping_ratio; }},
    GyratoryFieldRule{"sample_interval", "s", 0.0, 1e4, false, "0: 1/100 gyration",
                      [](const S& s) { return s.sample_interval; }},
    GyratoryFieldRule{"samples_per_decade", "", 0.0, 100.0, false, "0: uniform only",
                      [](const S& s) { return static_cast<double>(s.samples_per_decade); }},
    GyratoryFieldRule{"histogram_bins", "", 1.0, 1000.0, false, "",
                      [](const S& s) { return static_cast<double>(s.histogram_bins); }},
    GyratoryFieldRule{"snapshot_interval", "s", 0.0, 1e4, false, "0: none",
                      [](const S& s) { return s.snapshot_interval; }},
};

}  // namespace

std::span<const GyratoryFieldRule> GyratoryFieldRules() { return kRules; }

const GyratoryFieldRule* FindGyratoryFieldRule(const char* name) {
  for (const GyratoryFieldRule& rule : kRules) {
    if (std::strcmp(rule.name, name) == 0) return &rule;
  }
  return nullptr;
}

}  // namespace gyrocomp::core
