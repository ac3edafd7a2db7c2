#include "gradation_flag.h"

#include <charconv>
#include <cmath>
#include <string>

#include "errors.h"

namespace gyrocomp::cli {
namespace {

double Number(std::string_view flag, std::string_view entry, std::string_view text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [rest, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || rest != end || !std::isfinite(value)) {
    throw UsageError(std::string(flag) + " entry '" + std::string(entry) +
                     "': expected SIZE_MM:PERCENT_PASSING, e.g. 12.5:95");
  }
  return value;
}

}  // namespace

void ParseGradationSieves(std::string_view flag, std::string_view text, v1::Gradation* out) {
  out->clear_sieves();
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string_view entry = text.substr(start, comma - start);
    const std::size_t colon = entry.find(':');
    if (colon == std::string_view::npos) {
      throw UsageError(std::string(flag) + " entry '" + std::string(entry) +
                       "': expected SIZE_MM:PERCENT_PASSING, e.g. 12.5:95");
    }
    v1::Sieve* sieve = out->add_sieves();
    sieve->set_size_mm(Number(flag, entry, entry.substr(0, colon)));
    sieve->set_percent_passing(Number(flag, entry, entry.substr(colon + 1)));
    start = comma + 1;
  }
}

}  // namespace gyrocomp::cli
