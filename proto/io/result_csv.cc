#include "io/result_csv.h"

#include <charconv>
#include <initializer_list>
#include <system_error>

namespace gyrocomp::result_csv {
namespace {

constexpr double kMillimetresPerMetre = 1e3;
constexpr double kKilopascalsPerPascal = 1e-3;

void Row(std::string* out, std::initializer_list<std::string> cells) {
  bool first = true;
  for (const std::string& cell : cells) {
    if (!first) *out += ',';
    *out += cell;
    first = false;
  }
  *out += '\n';
}

}  // namespace

std::string Exact(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec != std::errc()) return "nan";  // cannot happen with 64 characters
  return std::string(buffer, end);
}

std::string CurveCsv(const v1::GyratoryResult& result) {
  std::string out;
  Row(&out, {"t_s", "t_hat", "t_tilde", "gyrations", "height_mm", "solid_fraction",
             "visco_plastic_solid_fraction", "pressure_kpa", "pressure_rms_kpa", "coordination",
             "kinetic_energy_j", "max_overlap_ratio", "core_solid_fraction"});
  for (const v1::CompactionSample& s : result.samples()) {
    Row(&out, {Exact(s.t()), Exact(s.t_hat()), Exact(s.t_tilde()), Exact(s.gyrations()),
               Exact(s.height() * kMillimetresPerMetre), Exact(s.solid_fraction()),
               s.has_visco_plastic_solid_fraction() ? Exact(s.visco_plastic_solid_fraction()) : "",
               Exact(s.pressure() * kKilopascalsPerPascal),
               Exact(s.pressure_rms() * kKilopascalsPerPascal), Exact(s.coordination()),
               Exact(s.kinetic_energy()), Exact(s.max_overlap_ratio()),
               s.has_core_solid_fraction() ? Exact(s.core_solid_fraction()) : ""});
  }
  return out;
}

std::string GyrationsCsv(const v1::GyratoryResult& result) {
  std::string out;
  Row(&out, {"gyration", "t_s", "height_mm", "solid_fraction", "air_voids_percent"});
  for (const v1::GyrationRow& g : result.gyrations()) {
    Row(&out, {std::to_string(g.gyration()), Exact(g.t()), Exact(g.height() * kMillimetresPerMetre),
               Exact(g.solid_fraction()), Exact(g.air_voids_percent())});
  }
  return out;
}

std::string HistogramsCsv(const v1::GyratoryResult& result) {
  std::string out;
  Row(&out, {"t_s", "bin", "f_over_mean_low", "f_over_mean_high", "density", "count"});
  for (const v1::ForceHistogram& h : result.histograms()) {
    for (int i = 0; i + 1 < h.edges_size(); ++i) {
      Row(&out, {Exact(h.t()), std::to_string(i), Exact(h.edges(i)), Exact(h.edges(i + 1)),
                 i < h.density_size() ? Exact(h.density(i)) : "",
                 i < h.counts_size() ? std::to_string(h.counts(i)) : ""});
    }
  }
  return out;
}

}  // namespace gyrocomp::result_csv
