// Quantities with units on the command line ("100kPa", "30 rpm", "0.25deg"),
// converted to the unit the API field carries (gyratory.pressure_kpa is in
// kPa, speed_rpm in rpm, viscosity_cp in cP, tilt_deg in degrees, lengths in
// mm, durations in s). A bad value throws CliError(kUsage) whose message
// names the flag, the value and the accepted units.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace gyrocomp::cli {

enum class Quantity {
  kPressure,   // -> kPa: Pa, kPa, MPa
  kSpeed,      // -> rpm: rpm, rad/s, Hz (revolutions per second)
  kViscosity,  // -> cP: cP, mPa.s, Pa.s
  kAngle,      // -> deg: deg, rad
  kDuration,   // -> s: s, ms
  kLength,     // -> mm: um, mm, cm, m
};

// The API unit a quantity is converted to ("kPa").
std::string_view ApiUnit(Quantity quantity);
// The accepted units, for help and errors: "Pa, kPa, MPa".
std::string AcceptedUnits(Quantity quantity);

// "100kPa" or "100 kPa" -> 100 (in ApiUnit). The number must be finite and
// not negative, and the unit is required (a bare "100" is ambiguous). `flag`
// ("--pressure") names the option in the error.
double ParseQuantity(std::string_view flag, std::string_view text, Quantity quantity);

// A comma-separated list, each item with its unit: "10kPa,100kPa,0.6MPa".
std::vector<double> ParseQuantityList(std::string_view flag, std::string_view text,
                                      Quantity quantity);

}  // namespace gyrocomp::cli
