#include "spec_flags.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "errors.h"
#include "gradation_flag.h"
#include "json_io.h"
#include "units.h"

namespace gyrocomp::cli {
namespace {

template <typename Integer>
Integer ParseInteger(std::string_view flag, const std::string& text, Integer min, Integer max) {
  Integer value{};
  const char* end = text.data() + text.size();
  const auto [rest, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || rest != end || value < min || value > max) {
    throw UsageError(std::string(flag) + " '" + text + "': expected an integer in [" +
                     std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return value;
}

// A plain number (no unit) with `low < value` (or <=) and `value <= high`.
double ParseNumber(std::string_view flag, const std::string& text, double low, bool low_open,
                   double high, const std::string& range) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [rest, error] = std::from_chars(text.data(), end, value);
  const bool in_range =
      std::isfinite(value) && (low_open ? value > low : value >= low) && value <= high;
  if (error != std::errc() || rest != end || !in_range) {
    throw UsageError(std::string(flag) + " '" + text + "': expected a number " + range);
  }
  return value;
}

void AddString(CLI::App* command, const std::string& name, std::optional<std::string>* target,
               const std::string& help) {
  command->add_option_function<std::string>(
      name, [target](const std::string& value) { *target = value; }, help);
}

std::string Units(Quantity quantity) { return " [" + AcceptedUnits(quantity) + "]"; }

}  // namespace

void AddSpecFlags(CLI::App* command, SpecFlags* f, SpecFlagSet set) {
  command->add_option("--spec", f->spec_path,
                      "A JobSpec JSON file (docs/spec.md); the flags below override its fields");
  if (set == SpecFlagSet::kAll) {
    AddString(command, "--pressure", &f->pressure,
              "Plate pressure sigma_n, e.g. 100kPa" + Units(Quantity::kPressure));
    AddString(command, "--speed", &f->speed,
              "Gyration speed n, e.g. 30rpm" + Units(Quantity::kSpeed) + " (Hz: revolutions/s)");
    AddString(command, "--viscosity", &f->viscosity,
              "Fluid viscosity eta_f, e.g. 100cP; 0cP: dry" + Units(Quantity::kViscosity));
  }
  AddString(command, "--angle,--tilt", &f->angle,
            "Mold tilt theta, e.g. 0.25deg" + Units(Quantity::kAngle));
  AddString(command, "--particles", &f->particles, "Number of particles, e.g. 2000");
  AddString(command, "--diameter", &f->diameter,
            "Mean particle diameter d, e.g. 2mm" + Units(Quantity::kLength));
  AddString(command, "--mold-diameter", &f->mold_diameter,
            "Mold diameter D, e.g. 20mm" + Units(Quantity::kLength));
  AddString(command, "--duration", &f->duration,
            "Stop after this much gyration time, e.g. 0.2s" + Units(Quantity::kDuration));
  AddString(command, "--gyrations", &f->gyrations, "Stop after this many gyrations, e.g. 5");
  AddString(command, "--target-phi", &f->target_phi,
            "Stop when the solid fraction reaches this, e.g. 0.62");
  AddString(command, "--sample-interval", &f->sample_interval,
            "Time between samples, e.g. 2ms" + Units(Quantity::kDuration));
  AddString(command, "--load-time", &f->load_time,
            "Ramp of the plate pressure, e.g. 10ms (default tau_i / 4; 0: at once)" +
                Units(Quantity::kDuration));
  AddString(command, "--stiffness-scale", &f->stiffness_scale,
            "Softening factor on Young's modulus, e.g. 0.05 (faster, less stiff)");
  AddString(command, "--gradation", &f->gradation,
            "Sieve analysis SIZE_MM:PERCENT_PASSING, largest first, e.g. "
            "19:100,12.5:95,9.5:89,4.75:63,2.36:39 (replaces the uniform sizes)");
  AddString(command, "--gradation-cut", &f->gradation_cut,
            "Smallest simulated size of the gradation, e.g. 2.36mm; finer goes into the mastic" +
                Units(Quantity::kLength));
  AddString(command, "--seed", &f->seed, "Random seed of the packing");
  AddString(command, "--threads", &f->threads, "Threads for the job's force pass");
  AddString(command, "--ranks", &f->ranks,
            "MPI ranks (processes) that run the job together, each with --threads threads "
            "(default 1; the server's max-ranks-per-job at most)");
}

void ApplySpecFlags(const SpecFlags& f, v1::JobSpec* spec) {
  // The job's, whatever its scene (the server allows 1 to its max-ranks-per-job for either).
  if (f.ranks) spec->set_ranks(ParseInteger<int>("--ranks", *f.ranks, 1, 4096));
  if (spec->scene_case() == v1::JobSpec::kFreeScene) {
    for (const auto& [flag, value] : {std::pair{"--pressure", &f.pressure},
                                      {"--speed", &f.speed},
                                      {"--viscosity", &f.viscosity},
                                      {"--angle", &f.angle},
                                      {"--particles", &f.particles},
                                      {"--diameter", &f.diameter},
                                      {"--mold-diameter", &f.mold_diameter},
                                      {"--duration", &f.duration},
                                      {"--gyrations", &f.gyrations},
                                      {"--target-phi", &f.target_phi},
                                      {"--sample-interval", &f.sample_interval},
                                      {"--load-time", &f.load_time},
                                      {"--stiffness-scale", &f.stiffness_scale},
                                      {"--seed", &f.seed},
                                      {"--threads", &f.threads},
                                      {"--gradation", &f.gradation},
                                      {"--gradation-cut", &f.gradation_cut}}) {
      if (value->has_value()) {
        throw UsageError(std::string(flag) + " sets a gyratory scene's field, but --spec '" +
                         f.spec_path + "' is a free scene");
      }
    }
    return;
  }
  v1::GyratoryScene* g = spec->mutable_gyratory();
  if (f.pressure)
    g->set_pressure_kpa(ParseQuantity("--pressure", *f.pressure, Quantity::kPressure));
  if (f.speed) g->set_speed_rpm(ParseQuantity("--speed", *f.speed, Quantity::kSpeed));
  if (f.viscosity) {
    g->set_viscosity_cp(ParseQuantity("--viscosity", *f.viscosity, Quantity::kViscosity));
  }
  if (f.angle) g->set_tilt_deg(ParseQuantity("--angle", *f.angle, Quantity::kAngle));
  if (f.diameter) {
    g->set_mean_diameter_mm(ParseQuantity("--diameter", *f.diameter, Quantity::kLength));
  }
  if (f.mold_diameter) {
    g->set_mold_diameter_mm(ParseQuantity("--mold-diameter", *f.mold_diameter, Quantity::kLength));
  }
  if (f.sample_interval) {
    g->set_sample_interval(
        ParseQuantity("--sample-interval", *f.sample_interval, Quantity::kDuration));
  }
  if (f.load_time) {
    g->set_load_time(ParseQuantity("--load-time", *f.load_time, Quantity::kDuration));
  }
  if (f.particles) {
    g->set_particle_count(
        ParseInteger<int>("--particles", *f.particles, 1, std::numeric_limits<int>::max()));
  }
  if (f.stiffness_scale) {
    g->set_stiffness_scale(
        ParseNumber("--stiffness-scale", *f.stiffness_scale, 0, true, 1e6, "> 0, e.g. 0.05"));
  }
  if (f.seed) {
    g->set_seed(ParseInteger<std::uint64_t>("--seed", *f.seed, 0,
                                            std::numeric_limits<std::uint64_t>::max()));
  }
  if (f.threads) g->set_threads(ParseInteger<int>("--threads", *f.threads, 1, 1024));
  if (f.gradation) ParseGradationSieves("--gradation", *f.gradation, g->mutable_gradation());
  if (f.gradation_cut) {
    g->mutable_gradation()->set_cut_mm(
        ParseQuantity("--gradation-cut", *f.gradation_cut, Quantity::kLength));
  }
  if (f.duration || f.gyrations || f.target_phi) {
    // The first criterion reached stops the run, so a file's criterion left
    // beside a flag's would cut the run short: the flags replace all three.
    g->set_duration(f.duration ? ParseQuantity("--duration", *f.duration, Quantity::kDuration) : 0);
    g->set_gyrations(
        f.gyrations ? ParseNumber("--gyrations", *f.gyrations, 0, true, 1e9, "> 0, e.g. 5") : 0);
    g->set_target_solid_fraction(f.target_phi ? ParseNumber("--target-phi", *f.target_phi, 0, true,
                                                            1, "in (0, 1], e.g. 0.62")
                                              : 0);
  }
}

v1::JobSpec BuildJobSpec(const SpecFlags& flags) {
  v1::JobSpec spec;
  if (!flags.spec_path.empty()) {
    spec = ReadJobSpecFile(flags.spec_path);
  } else {
    spec.mutable_gyratory();
  }
  ApplySpecFlags(flags, &spec);
  return spec;
}

}  // namespace gyrocomp::cli
