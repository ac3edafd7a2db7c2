#include "gyratory_output.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>

namespace gyrocomp::server {
namespace {

constexpr double kKilopascalsPerPascal = 1e-3;

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string General(double v, int digits = 4) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

}  // namespace

double FractionDone(const core::GyratorySpec& spec, const core::CompactionSample& sample,
                    double initial_solid_fraction) {
  double done = 0.0;
  if (spec.duration > 0.0) done = std::max(done, sample.time / spec.duration);
  if (spec.gyrations > 0.0) done = std::max(done, sample.gyrations / spec.gyrations);
  if (spec.target_solid_fraction > 0.0) {
    const double span = spec.target_solid_fraction - initial_solid_fraction;
    const double gained = sample.solid_fraction - initial_solid_fraction;
    done = std::max(done, span > 0.0 ? gained / span : 1.0);
  }
  return std::clamp(done, 0.0, 1.0);
}

ProgressPrinter::ProgressPrinter(const core::GyratorySpec& spec, std::ostream& out, Clock clock,
                                 double interval)
    : spec_(spec),
      out_(out),
      clock_(std::move(clock)),
      interval_(interval),
      last_print_(clock_()) {}

void ProgressPrinter::OnStage(const core::StageReport& stage) {
  out_ << "stage " << stage.name << " done: clock " << General(stage.end_time) << " s, phi "
       << Fixed(stage.solid_fraction, 4) << ", kinetic energy " << General(stage.kinetic_energy, 3)
       << " J, " << Fixed(stage.wall_seconds, 1) << " s wall";
  if (!stage.note.empty()) out_ << " (" << stage.note << ")";
  out_ << "\n";
  // Only stage IV samples, so say what the quiet stretch before it is.
  if (stage.name == "fill") {
    out_ << "settling under gravity (at most " << General(spec_.settle_max_time)
         << " s simulated)\n";
  } else if (stage.name == "tilt") {
    out_ << "loading to " << General(spec_.pressure * kKilopascalsPerPascal)
         << " kPa and gyrating at " << General(spec_.gyration_speed * 60.0) << " rpm\n";
  }
  out_.flush();
}

void ProgressPrinter::OnSample(const core::CompactionSample& sample) {
  if (!have_initial_) {
    have_initial_ = true;
    initial_solid_fraction_ = sample.solid_fraction;
  }
  const double now = clock_();
  if (now - last_print_ < interval_) return;
  last_print_ = now;
  const double percent = 100.0 * FractionDone(spec_, sample, initial_solid_fraction_);
  out_ << "t = " << Fixed(sample.time, 4) << " s  gyrations " << Fixed(sample.gyrations, 3)
       << "  phi " << Fixed(sample.solid_fraction, 4) << "  pressure "
       << Fixed(sample.pressure * kKilopascalsPerPascal, 1) << " kPa  " << Fixed(percent, 0)
       << "% done" << std::endl;
}

void ProgressPrinter::OnProgress(const std::string& stage, double engine_time) {
  const double now = clock_();
  if (now - last_print_ < interval_) return;
  last_print_ = now;
  out_ << stage << ": clock " << Fixed(engine_time, 4) << " s" << std::endl;
}

core::GyratoryHooks ProgressPrinter::Hooks() {
  core::GyratoryHooks hooks;
  hooks.on_sample = [this](const core::CompactionSample& s) { OnSample(s); };
  hooks.on_stage = [this](const core::StageReport& s) { OnStage(s); };
  hooks.on_progress = [this](const std::string& stage, double t) { OnProgress(stage, t); };
  return hooks;
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string Summary(const v1::GyratoryResult& result) {
  std::ostringstream out;
  out << "stopped: " << (result.stop_reason().empty() ? "(none)" : result.stop_reason());
  if (result.samples_size() > 0) {
    const v1::CompactionSample& last = result.samples(result.samples_size() - 1);
    out << " at t = " << General(last.t()) << " s, " << Fixed(last.gyrations(), 3)
        << " gyrations; final phi = " << Fixed(last.solid_fraction(), 4);
    if (last.has_core_solid_fraction()) out << ", core " << Fixed(last.core_solid_fraction(), 4);
    if (last.has_visco_plastic_solid_fraction()) {
      out << " (visco-plastic " << Fixed(last.visco_plastic_solid_fraction(), 4) << ")";
    }
  }
  out << "\n";
  if (result.has_fits()) {
    const v1::CompactionFits& fits = result.fits();
    out << "fits of phi(t), t >= " << General(fits.fit_start()) << " s:\n";
    for (const v1::CompactionFit& f : fits.laws()) {
      char line[128];
      // A fit without a solution has no R^2 (NaN; 0 in older results).
      const bool solved = f.converged() || std::any_of(f.parameters().begin(), f.parameters().end(),
                                                       [](const v1::FitParameter& p) {
                                                         return std::isfinite(p.value());
                                                       });
      const bool identified = f.identifiable() || (f.converged() && f.message().empty());
      std::snprintf(line, sizeof line, "  %-22s R^2 = %-9s %s", f.law().c_str(),
                    solved ? General(f.r_squared(), 5).c_str() : "-",
                    identified ? "identified" : (solved ? "" : "failed"));
      out << line;
      if (!identified && !f.message().empty()) out << (solved ? "" : ": ") << f.message();
      out << "\n";
    }
    out << "best law: " << (fits.best().empty() ? "none (no law identifiable)" : fits.best())
        << "\n";
    if (fits.has_creep() && fits.creep().points() >= 3) {
      out << "creep d phi / d ln t, t >= " << General(fits.creep().window_start(), 3)
          << " s: " << General(fits.creep().slope(), 3) << " +- "
          << General(fits.creep().standard_error(), 2);
      if (fits.has_core_creep()) {
        out << " (core " << General(fits.core_creep().slope(), 3) << " +- "
            << General(fits.core_creep().standard_error(), 2) << ")";
      }
      out << "\n";
    }
  }
  const v1::TimeScales& ts = result.time_scales();
  out << "time scales: tau_s = " << General(ts.shear_time())
      << " s, tau_v = " << General(ts.viscous_time())
      << " s, tau_i = " << General(ts.inertial_time())
      << " s, I_v = " << General(ts.viscous_number()) << ", I = " << General(ts.inertial_number())
      << "\n";
  if (result.has_elastic()) {
    const v1::ElasticCorrection& e = result.elastic();
    out << "elastic correction: delta_n / r = " << General(e.overlap_ratio())
        << ", delta_phi_e = " << General(e.delta_phi()) << " (Monte Carlo "
        << General(e.monte_carlo_delta_phi()) << " +- "
        << General(e.monte_carlo_standard_error(), 2) << ")\n";
  }
  return out.str();
}

}  // namespace gyrocomp::server
