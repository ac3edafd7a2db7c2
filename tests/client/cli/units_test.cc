// The unit parser: every unit of every quantity, the conversions to the
// API's units, and errors that name the flag, the value and the accepted units.
#include "units.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "errors.h"

namespace gyrocomp::cli {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

struct Case {
  Quantity quantity;
  const char* text;
  double expected;  // in the API unit
};

TEST(Units, EveryUnitConvertsToTheApiUnit) {
  const double pi = std::numbers::pi;
  const Case cases[] = {
      {Quantity::kPressure, "100kPa", 100},   {Quantity::kPressure, "1e5Pa", 100},
      {Quantity::kPressure, "0.6MPa", 600},   {Quantity::kPressure, "10 kPa", 10},
      {Quantity::kSpeed, "30rpm", 30},        {Quantity::kSpeed, "30RPM", 30},
      {Quantity::kSpeed, "0.5Hz", 30},        {Quantity::kSpeed, "3.14159265358979rad/s", 30},
      {Quantity::kViscosity, "100cP", 100},   {Quantity::kViscosity, "100mPa.s", 100},
      {Quantity::kViscosity, "0.1Pa.s", 100}, {Quantity::kViscosity, "0.1 Pa s", 100},
      {Quantity::kViscosity, "0cP", 0},       {Quantity::kAngle, "0.25deg", 0.25},
      {Quantity::kAngle, "0.25°", 0.25},      {Quantity::kAngle, "0.004363323129985824rad", 0.25},
      {Quantity::kDuration, "0.2s", 0.2},     {Quantity::kDuration, "20ms", 0.02},
      {Quantity::kLength, "2mm", 2},          {Quantity::kLength, "0.002m", 2},
      {Quantity::kLength, "2cm", 20},         {Quantity::kLength, "500um", 0.5},
  };
  for (const Case& c : cases) {
    EXPECT_NEAR(ParseQuantity("--x", c.text, c.quantity), c.expected, 1e-9 * (1 + c.expected))
        << c.text;
  }
  EXPECT_NEAR(ParseQuantity("--speed", "1rad/s", Quantity::kSpeed), 60 / (2 * pi), 1e-12);
}

TEST(Units, AcceptedUnitsAreListedForEachQuantity) {
  EXPECT_EQ(AcceptedUnits(Quantity::kPressure), "Pa, kPa, MPa");
  EXPECT_EQ(AcceptedUnits(Quantity::kSpeed), "rpm, rad/s, Hz");
  EXPECT_EQ(AcceptedUnits(Quantity::kViscosity), "cP, mPa.s, Pa.s");
  EXPECT_EQ(AcceptedUnits(Quantity::kAngle), "deg, rad");
  EXPECT_EQ(AcceptedUnits(Quantity::kDuration), "s, ms");
  EXPECT_EQ(AcceptedUnits(Quantity::kLength), "um, mm, cm, m");
  EXPECT_EQ(ApiUnit(Quantity::kPressure), "kPa");
  EXPECT_EQ(ApiUnit(Quantity::kViscosity), "cP");
}

std::string ErrorOf(std::string_view flag, std::string_view text, Quantity quantity) {
  try {
    ParseQuantity(flag, text, quantity);
  } catch (const CliError& e) {
    EXPECT_EQ(e.code(), kUsage);
    return e.what();
  }
  ADD_FAILURE() << text << " was accepted";
  return "";
}

TEST(Units, AnUnknownUnitNamesTheFlagTheValueAndTheAcceptedUnits) {
  EXPECT_THAT(ErrorOf("--pressure", "100kpa", Quantity::kPressure),
              AllOf(HasSubstr("--pressure '100kpa'"), HasSubstr("unknown unit 'kpa'"),
                    HasSubstr("Pa, kPa, MPa"), HasSubstr("e.g. --pressure 100kPa")));
  // mPa is a viscosity's prefix, not a pressure: never silently MPa.
  EXPECT_THAT(ErrorOf("--pressure", "1mPa", Quantity::kPressure), HasSubstr("unknown unit 'mPa'"));
  EXPECT_THAT(ErrorOf("--speed", "30rps", Quantity::kSpeed), HasSubstr("rpm, rad/s, Hz"));
  EXPECT_THAT(ErrorOf("--viscosity", "1P", Quantity::kViscosity), HasSubstr("cP, mPa.s, Pa.s"));
  EXPECT_THAT(ErrorOf("--angle", "1grad", Quantity::kAngle), HasSubstr("deg, rad"));
  EXPECT_THAT(ErrorOf("--duration", "1min", Quantity::kDuration), HasSubstr("s, ms"));
  EXPECT_THAT(ErrorOf("--diameter", "2in", Quantity::kLength), HasSubstr("um, mm, cm, m"));
}

TEST(Units, AMissingUnitABadNumberOrANegativeValueIsRefused) {
  EXPECT_THAT(ErrorOf("--pressure", "100", Quantity::kPressure),
              AllOf(HasSubstr("--pressure '100'"), HasSubstr("the unit is missing")));
  EXPECT_THAT(
      ErrorOf("--speed", "fast", Quantity::kSpeed),
      AllOf(HasSubstr("--speed 'fast'"), HasSubstr("expected a number followed by a unit")));
  EXPECT_THAT(ErrorOf("--speed", "", Quantity::kSpeed), HasSubstr("expected a number"));
  EXPECT_THAT(ErrorOf("--pressure", "-5kPa", Quantity::kPressure),
              HasSubstr("must be finite and >= 0"));
  EXPECT_THAT(ErrorOf("--pressure", "infkPa", Quantity::kPressure),
              HasSubstr("must be finite and >= 0"));
  EXPECT_THAT(ErrorOf("--pressure", "nankPa", Quantity::kPressure),
              HasSubstr("must be finite and >= 0"));
}

TEST(Units, AListParsesEveryItemWithItsOwnUnit) {
  EXPECT_THAT(ParseQuantityList("--pressure", "10kPa,100kPa,0.6MPa", Quantity::kPressure),
              ::testing::ElementsAre(10, 100, 600));
  EXPECT_THAT(ParseQuantityList("--viscosity", "0cP, 1Pa.s", Quantity::kViscosity),
              ::testing::ElementsAre(0, 1000));
  EXPECT_THROW(ParseQuantityList("--pressure", "10kPa,,20kPa", Quantity::kPressure), CliError);
  EXPECT_THROW(ParseQuantityList("--pressure", "10kPa,20", Quantity::kPressure), CliError);
}

}  // namespace
}  // namespace gyrocomp::cli
