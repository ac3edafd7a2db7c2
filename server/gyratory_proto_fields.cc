#include "gyratory_proto_fields.h"

#include <array>
#include <cstring>

namespace gyrocomp::server {
namespace {

using S = core::GyratorySpec;

// Units of the GyratoryScene message, as factors to SI.
constexpr double kMillimetre = 1e-3;  // m
constexpr double kKilopascal = 1e3;   // Pa
constexpr double kCentipoise = 1e-3;  // Pa s
constexpr double kRpm = 1.0 / 60.0;   // rev/s

const std::array kFields = {
    GyratoryProtoField{"mean_diameter_mm", "mean_diameter", "mm", kMillimetre,
                       [](S& s) -> CoreFieldRef { return &s.mean_diameter; }},
    GyratoryProtoField{"size_spread", "size_spread", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.size_spread; }},
    GyratoryProtoField{"wall_friction", "wall_friction", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.wall_friction; }},
    GyratoryProtoField{"particle_count", "particle_count", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.particle_count; }},
    GyratoryProtoField{"fill_height_mm", "fill_height", "mm", kMillimetre,
                       [](S& s) -> CoreFieldRef { return &s.fill_height; }},
    GyratoryProtoField{"mold_diameter_mm", "mold_diameter", "mm", kMillimetre,
                       [](S& s) -> CoreFieldRef { return &s.mold_diameter; },
                       core::kDefaultMoldDiameterD},
    GyratoryProtoField{"tilt_deg", "tilt", "deg", core::kDegree,
                       [](S& s) -> CoreFieldRef { return &s.tilt; }},
    GyratoryProtoField{"speed_rpm", "gyration_speed", "rpm", kRpm,
                       [](S& s) -> CoreFieldRef { return &s.gyration_speed; }},
    GyratoryProtoField{"pressure_kpa", "pressure", "kPa", kKilopascal,
                       [](S& s) -> CoreFieldRef { return &s.pressure; }},
    GyratoryProtoField{"viscosity_cp", "lubrication.viscosity", "cP", kCentipoise,
                       [](S& s) -> CoreFieldRef { return &s.lubrication.viscosity; }},
    GyratoryProtoField{"lubrication_cutoff_max_d", "lubrication.cutoff_max", "d", kPerMeanDiameter,
                       [](S& s) -> CoreFieldRef { return &s.lubrication.cutoff_max; },
                       core::kDefaultLubricationCutoffMaxD, true},
    GyratoryProtoField{"lubrication_cutoff_min_d", "lubrication.cutoff_min", "d", kPerMeanDiameter,
                       [](S& s) -> CoreFieldRef { return &s.lubrication.cutoff_min; },
                       core::kDefaultLubricationCutoffMinD, true},
    GyratoryProtoField{"lubrication_walls", "lubrication.walls", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.lubrication.walls; }},
    GyratoryProtoField{"lubrication_single_precision", "lubrication.single_precision", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.lubrication.single_precision; }},
    GyratoryProtoField{"rayleigh_fraction", "rayleigh_fraction", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.rayleigh_fraction; }},
    GyratoryProtoField{"time_step", "time_step", "s", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.time_step; }},
    GyratoryProtoField{"stiffness_scale", "stiffness_scale", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.stiffness_scale; }},
    GyratoryProtoField{"skin", "skin", "m", 1.0, [](S& s) -> CoreFieldRef { return &s.skin; }},
    GyratoryProtoField{"seed", "seed", "", 1.0, [](S& s) -> CoreFieldRef { return &s.seed; }},
    GyratoryProtoField{"threads", "threads", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.threads; }},
    GyratoryProtoField{"duration", "duration", "s", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.duration; }},
    GyratoryProtoField{"gyrations", "gyrations", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.gyrations; }},
    GyratoryProtoField{"target_solid_fraction", "target_solid_fraction", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.target_solid_fraction; }},
    GyratoryProtoField{"settle_energy_ratio", "settle_energy_ratio", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.settle_energy_ratio; }},
    GyratoryProtoField{"settle_max_time", "settle_max_time", "s", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.settle_max_time; }},
    GyratoryProtoField{"settle_in_fluid", "settle_in_fluid", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.settle_in_fluid; }},
    GyratoryProtoField{"tilt_time", "tilt_time", "s", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.tilt_time; }},
    GyratoryProtoField{"load_time", "load_time", "s", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.load_time; }},
    GyratoryProtoField{"plate_mass", "plate_mass", "kg", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.plate_mass; }},
    GyratoryProtoField{"plate_damping_ratio", "plate_damping_ratio", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.plate_damping_ratio; }},
    GyratoryProtoField{"core_margin_d", "core_margin", "d", kPerMeanDiameter,
                       [](S& s) -> CoreFieldRef { return &s.core_margin; },
                       core::kDefaultCoreMarginD},
    GyratoryProtoField{"sample_interval", "sample_interval", "s", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.sample_interval; }},
    GyratoryProtoField{"samples_per_decade", "samples_per_decade", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.samples_per_decade; }},
    GyratoryProtoField{"histogram_bins", "histogram_bins", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.histogram_bins; }},
    GyratoryProtoField{"snapshot_interval", "snapshot_interval", "s", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.snapshot_interval; }},
    GyratoryProtoField{"snapshot_stages", "snapshot_stages", "", 1.0,
                       [](S& s) -> CoreFieldRef { return &s.snapshot_stages; }},
};

}  // namespace

std::span<const GyratoryProtoField> GyratoryProtoFields() { return kFields; }

const GyratoryProtoField* FindGyratoryProtoField(const char* proto) {
  for (const GyratoryProtoField& field : kFields) {
    if (std::strcmp(field.proto, proto) == 0) return &field;
  }
  return nullptr;
}

}  // namespace gyrocomp::server
