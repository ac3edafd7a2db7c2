#include "format.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace gyrocomp::cli {

std::string General(double value, int significant) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", significant, value);
  return buffer;
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string Exact(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string StateName(v1::Job::State state) {
  return state == v1::Job::STATE_UNSPECIFIED ? "UNKNOWN" : v1::Job::State_Name(state);
}

std::optional<v1::Job::State> ParseState(std::string_view name) {
  std::string upper;
  for (const char c : name) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper == "CANCELED") upper = "CANCELLED";
  v1::Job::State state{};
  if (upper.empty() || upper == "STATE_UNSPECIFIED" || !v1::Job::State_Parse(upper, &state)) {
    return std::nullopt;
  }
  return state;
}

bool IsFinal(v1::Job::State state) {
  return state == v1::Job::SUCCEEDED || state == v1::Job::FAILED || state == v1::Job::CANCELLED;
}

std::string FormatTime(const google::protobuf::Timestamp& time) {
  if (time.seconds() == 0 && time.nanos() == 0) return "-";
  const std::time_t seconds = static_cast<std::time_t>(time.seconds());
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M:%SZ", &utc);
  return buffer;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long total = std::lround(seconds);
  char buffer[32];
  if (total < 60) {
    std::snprintf(buffer, sizeof buffer, "%lds", total);
  } else if (total < 3600) {
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", total / 60, total % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", total / 3600, (total % 3600) / 60);
  }
  return buffer;
}

std::string SceneSummary(const v1::JobSpec& spec) {
  switch (spec.scene_case()) {
    case v1::JobSpec::kGyratory: {
      // What is set: an effective spec (the server's) sets every field.
      const v1::GyratoryScene& g = spec.gyratory();
      std::string out = "gyratory";
      if (g.fill_height_mm() > 0) {
        out += " H=" + General(g.fill_height_mm()) + "mm";
      } else if (g.has_particle_count()) {
        out += " N=" + std::to_string(g.particle_count());
      }
      if (g.has_pressure_kpa()) out += " " + General(g.pressure_kpa()) + "kPa";
      if (g.has_speed_rpm()) out += " " + General(g.speed_rpm()) + "rpm";
      if (g.has_viscosity_cp()) out += " " + General(g.viscosity_cp()) + "cP";
      return out;
    }
    case v1::JobSpec::kFreeScene: {
      const v1::FreeScene& f = spec.free_scene();
      return "free N=" + std::to_string(f.particles_size() + f.random_fill().count()) + " " +
             General(f.duration()) + "s";
    }
    case v1::JobSpec::SCENE_NOT_SET:
      break;
  }
  return "-";
}

const v1::GyratoryScene& EffectiveGyratory(const v1::Job& job) {
  return job.effective_spec().has_gyratory() ? job.effective_spec().gyratory()
                                             : job.spec().gyratory();
}

std::string SceneSummary(const v1::Job& job) {
  if (job.effective_spec().has_gyratory()) return SceneSummary(job.effective_spec());
  if (!job.spec().has_free_scene() || job.particle_count() == 0) return SceneSummary(job.spec());
  return "free N=" + std::to_string(job.particle_count()) + " " +
         General(job.spec().free_scene().duration()) + "s";
}

std::string StopSummary(const v1::GyratoryScene& g) {
  std::string out;
  const auto add = [&out](const std::string& part) { out += (out.empty() ? "" : " or ") + part; };
  if (g.duration() > 0) add("t = " + General(g.duration()) + " s");
  if (g.gyrations() > 0) add(General(g.gyrations()) + " gyrations");
  if (g.target_solid_fraction() > 0) add("phi = " + General(g.target_solid_fraction()));
  return out.empty() ? "none set" : out;
}

std::string ProgressSummary(const v1::Job& job) {
  const v1::JobProgress& p = job.progress();
  if (p.samples() == 0) return job.state() == v1::Job::SUCCEEDED ? "100%" : "-";
  return Fixed(100 * p.fraction_done(), 0) + "% phi " + Fixed(p.solid_fraction(), 4);
}

}  // namespace gyrocomp::cli
