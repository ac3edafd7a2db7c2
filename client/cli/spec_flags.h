// A JobSpec from the command line: an optional --spec JSON file, then the
// gyratory flags with units on top (--pressure 100kPa --speed 30rpm ...).
// Without --spec the base is an empty gyratory scene (the server's defaults).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::cli {

// As typed; parsed and range-checked by ApplySpecFlags.
struct SpecFlags {
  std::string spec_path;                       // empty: no file
  std::optional<std::string> pressure;         // gyratory.pressure_kpa
  std::optional<std::string> speed;            // gyratory.speed_rpm
  std::optional<std::string> viscosity;        // gyratory.viscosity_cp
  std::optional<std::string> angle;            // gyratory.tilt_deg
  std::optional<std::string> diameter;         // gyratory.mean_diameter_mm
  std::optional<std::string> mold_diameter;    // gyratory.mold_diameter_mm
  std::optional<std::string> sample_interval;  // gyratory.sample_interval
  std::optional<std::string> load_time;        // gyratory.load_time
  std::optional<std::string> particles;        // gyratory.particle_count
  std::optional<std::string> stiffness_scale;  // gyratory.stiffness_scale
  std::optional<std::string> seed;             // gyratory.seed
  std::optional<std::string> threads;          // gyratory.threads
  std::optional<std::string> ranks;            // ranks (the job's MPI ranks)
  std::optional<std::string> gradation;        // gyratory.gradation.sieves, "19:100,12.5:95,..."
  std::optional<std::string> gradation_cut;    // gyratory.gradation.cut_mm
  // The stop criteria: given any of them, they replace the file's three.
  std::optional<std::string> duration;    // gyratory.duration
  std::optional<std::string> gyrations;   // gyratory.gyrations
  std::optional<std::string> target_phi;  // gyratory.target_solid_fraction
};

enum class SpecFlagSet {
  kAll,        // submit: every flag
  kSweepBase,  // sweep: all but --pressure, --speed, --viscosity (the sweep's lists)
};

// Registers --spec and the scene flags on `command`, writing into `flags`
// (which must outlive the parse).
void AddSpecFlags(CLI::App* command, SpecFlags* flags, SpecFlagSet set = SpecFlagSet::kAll);

// Sets the fields the flags name on `spec` (a gyratory scene; an unset scene
// becomes one). Throws CliError(kUsage) naming the flag, its value and the
// accepted units or range, or when `spec` is a free scene.
void ApplySpecFlags(const SpecFlags& flags, v1::JobSpec* spec);

// The --spec file (or an empty gyratory scene) with the flags applied.
v1::JobSpec BuildJobSpec(const SpecFlags& flags);

}  // namespace gyrocomp::cli
