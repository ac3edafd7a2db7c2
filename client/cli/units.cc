#include "units.h"

#include <charconv>
#include <cmath>
#include <numbers>

#include "errors.h"

namespace gyrocomp::cli {
namespace {

// A spelling of a unit and its factor to the quantity's API unit.
struct Unit {
  std::string_view spelling;
  double factor;
  bool listed;  // shown in "accepted units" (aliases are accepted but not listed)
};

constexpr double kRpmPerRadPerSecond = 60.0 / (2.0 * std::numbers::pi);
constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

std::vector<Unit> UnitsOf(Quantity quantity) {
  switch (quantity) {
    case Quantity::kPressure:
      return {{"Pa", 1e-3, true}, {"kPa", 1.0, true}, {"MPa", 1e3, true}};
    case Quantity::kSpeed:
      return {{"rpm", 1.0, true},
              {"rad/s", kRpmPerRadPerSecond, true},
              {"Hz", 60.0, true},
              {"RPM", 1.0, false},
              {"1/min", 1.0, false}};
    case Quantity::kViscosity:
      return {{"cP", 1.0, true},     {"mPa.s", 1.0, true},  {"Pa.s", 1e3, true},
              {"mPas", 1.0, false},  {"mPa s", 1.0, false}, {"Pa s", 1e3, false},
              {"mPa*s", 1.0, false}, {"Pa*s", 1e3, false},  {"mPa·s", 1.0, false},
              {"Pa·s", 1e3, false},  {"cp", 1.0, false}};
    case Quantity::kAngle:
      return {{"deg", 1.0, true}, {"rad", kDegreesPerRadian, true}, {"°", 1.0, false}};
    case Quantity::kDuration:
      return {{"s", 1.0, true}, {"ms", 1e-3, true}};
    case Quantity::kLength:
      return {{"um", 1e-3, true},
              {"mm", 1.0, true},
              {"cm", 10.0, true},
              {"m", 1e3, true},
              {"µm", 1e-3, false}};
  }
  return {};
}

std::string_view Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

std::string Example(Quantity quantity) {
  switch (quantity) {
    case Quantity::kPressure:
      return "100kPa";
    case Quantity::kSpeed:
      return "30rpm";
    case Quantity::kViscosity:
      return "100cP";
    case Quantity::kAngle:
      return "0.25deg";
    case Quantity::kDuration:
      return "0.2s";
    case Quantity::kLength:
      return "2mm";
  }
  return "";
}

}  // namespace

std::string_view ApiUnit(Quantity quantity) {
  switch (quantity) {
    case Quantity::kPressure:
      return "kPa";
    case Quantity::kSpeed:
      return "rpm";
    case Quantity::kViscosity:
      return "cP";
    case Quantity::kAngle:
      return "deg";
    case Quantity::kDuration:
      return "s";
    case Quantity::kLength:
      return "mm";
  }
  return "";
}

std::string AcceptedUnits(Quantity quantity) {
  std::string out;
  for (const Unit& unit : UnitsOf(quantity)) {
    if (!unit.listed) continue;
    if (!out.empty()) out += ", ";
    out += unit.spelling;
  }
  return out;
}

double ParseQuantity(std::string_view flag, std::string_view text, Quantity quantity) {
  const std::string_view value = Trim(text);
  const std::string quoted = std::string(flag) + " '" + std::string(text) + "'";
  const std::string accepted = "accepted units: " + AcceptedUnits(quantity) + " (e.g. " +
                               std::string(flag) + " " + Example(quantity) + ")";
  double number = 0;
  const char* begin = value.data();
  const char* end = value.data() + value.size();
  const auto [rest, error] = std::from_chars(begin, end, number);
  if (error != std::errc() || rest == begin) {
    throw UsageError(quoted + ": expected a number followed by a unit; " + accepted);
  }
  if (!std::isfinite(number) || number < 0) {
    throw UsageError(quoted + ": the value must be finite and >= 0; " + accepted);
  }
  const std::string_view unit = Trim(std::string_view(rest, static_cast<std::size_t>(end - rest)));
  if (unit.empty()) throw UsageError(quoted + ": the unit is missing; " + accepted);
  for (const Unit& known : UnitsOf(quantity)) {
    if (known.spelling == unit) return number * known.factor;
  }
  throw UsageError(quoted + ": unknown unit '" + std::string(unit) + "'; " + accepted);
}

std::vector<double> ParseQuantityList(std::string_view flag, std::string_view text,
                                      Quantity quantity) {
  std::vector<double> values;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string_view item = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    values.push_back(ParseQuantity(flag, item, quantity));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return values;
}

}  // namespace gyrocomp::cli
