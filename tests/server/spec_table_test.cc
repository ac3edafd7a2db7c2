// The gyratory spec's one field table (gyratory_proto_fields.h on the API's
// side, gyrocomp/core/gyratory_fields.h for the ranges, GyratorySpec for the
// defaults): it covers every scalar field of the message, the effective
// spec it makes converts back to the same bits, and docs/spec.md's
// GyratoryScene table states the same units, defaults and ranges.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "gyratory_proto_fields.h"
#include "gyrocomp/core/gyratory_fields.h"
#include "spec_conversion.h"

namespace gyrocomp::server {
namespace {

using google::protobuf::FieldDescriptor;

// A row's value in core's spec as a double (ints and flags too), nullopt when unset.
std::optional<double> CoreValue(const GyratoryProtoField& row, core::GyratorySpec spec) {
  return std::visit(
      [](auto* v) -> std::optional<double> {
        using T = std::remove_pointer_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::optional<double>>) {
          return *v;
        } else {
          return static_cast<double>(*v);
        }
      },
      row.ref(spec));
}

bool IsFlag(const GyratoryProtoField& row) {
  core::GyratorySpec spec;
  return std::holds_alternative<bool*>(row.ref(spec));
}

TEST(SpecTableTest, EveryScalarFieldOfTheMessageHasOneRowAndEveryRowAField) {
  const google::protobuf::Descriptor* message = v1::GyratoryScene::descriptor();
  for (int i = 0; i < message->field_count(); ++i) {
    const FieldDescriptor* field = message->field(i);
    if (field->is_repeated() || field->type() == FieldDescriptor::TYPE_MESSAGE) continue;
    EXPECT_NE(FindGyratoryProtoField(field->name().c_str()), nullptr) << field->name();
  }
  std::map<std::string, int> seen;
  for (const GyratoryProtoField& row : GyratoryProtoFields()) {
    EXPECT_NE(message->FindFieldByName(row.proto), nullptr) << row.proto;
    EXPECT_EQ(++seen[row.proto], 1) << row.proto;
  }
  // Every range of core's rules belongs to a field of the API.
  for (const core::GyratoryFieldRule& rule : core::GyratoryFieldRules()) {
    bool found = false;
    for (const GyratoryProtoField& row : GyratoryProtoFields()) {
      found = found || std::strcmp(row.core, rule.name) == 0;
    }
    EXPECT_TRUE(found) << rule.name;
  }
}

// A field without presence always sets core's value, so core's default for
// it must be the message's zero: otherwise leaving it out would not mean
// "the default".
TEST(SpecTableTest, FieldsWithoutPresenceHaveTheMessagesZeroAsCoresDefault) {
  for (const GyratoryProtoField& row : GyratoryProtoFields()) {
    const FieldDescriptor* field = v1::GyratoryScene::descriptor()->FindFieldByName(row.proto);
    if (field->has_presence()) continue;
    EXPECT_EQ(CoreValue(row, core::GyratorySpec{}), 0.0) << row.proto;
  }
}

// The effective spec (every default filled in, in the API's units) runs
// with the same bits as the spec it came from.
TEST(SpecTableTest, TheEffectiveSpecConvertsBackToTheSameBits) {
  v1::GyratoryScene tiny;
  tiny.set_particle_count(150);
  tiny.set_mold_diameter_mm(16);
  tiny.set_viscosity_cp(0);
  tiny.set_stiffness_scale(0.005);
  tiny.set_duration(0.02);
  tiny.set_load_time(0.01);
  tiny.set_lubrication_cutoff_min_d(0.2);
  for (const v1::GyratoryScene& scene : {v1::GyratoryScene(), tiny}) {
    const core::GyratorySpec before = FromProto(scene);
    const v1::GyratoryScene effective = EffectiveGyratory(scene);
    const core::GyratorySpec after = FromProto(effective);
    for (const GyratoryProtoField& row : GyratoryProtoFields()) {
      const FieldDescriptor* field = v1::GyratoryScene::descriptor()->FindFieldByName(row.proto);
      // Each field is stated, bar the ones resolved only by the run (load_time: tau_i / 4).
      if (field->has_presence() && std::strcmp(row.proto, "load_time") != 0) {
        EXPECT_TRUE(effective.GetReflection()->HasField(effective, field)) << row.proto;
      }
      if (row.zero_means_d > 0.0 || std::strcmp(row.proto, "wall_friction") == 0) continue;
      EXPECT_EQ(CoreValue(row, after), CoreValue(row, before)) << row.proto;
    }
    // Defaults that are multiples of d, and the walls' friction, resolve to the same bits.
    EXPECT_EQ(core::GyratoryMoldDiameter(after), core::GyratoryMoldDiameter(before));
    EXPECT_EQ(core::GyratoryCoreMargin(after), core::GyratoryCoreMargin(before));
    const double d = before.mean_diameter;
    const auto cutoff = [d](double set, double default_d) { return set > 0 ? set : default_d * d; };
    EXPECT_EQ(after.lubrication.cutoff_max,
              cutoff(before.lubrication.cutoff_max, core::kDefaultLubricationCutoffMaxD));
    EXPECT_EQ(after.lubrication.cutoff_min,
              cutoff(before.lubrication.cutoff_min, core::kDefaultLubricationCutoffMinD));
    EXPECT_EQ(after.wall_friction < 0 ? after.material.friction : after.wall_friction,
              before.wall_friction < 0 ? before.material.friction : before.wall_friction);
    EXPECT_EQ(after.material.youngs_modulus, before.material.youngs_modulus);
    EXPECT_EQ(effective.material().youngs_modulus(), core::Material{}.youngs_modulus);
  }
}

// docs/spec.md --------------------------------------------------------------

struct DocsRow {
  std::string unit;
  std::string default_text;
  std::string allowed;
};

// The GyratoryScene table of docs/spec.md, by field name.
std::map<std::string, DocsRow> DocsGyratoryTable() {
  std::ifstream in(std::filesystem::path(GYROCOMP_EXAMPLES_DIR) / ".." / "spec.md");
  std::map<std::string, DocsRow> rows;
  std::string line;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## GyratoryScene";
    if (!in_section || line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream stream(line.substr(1));
    for (std::string cell; std::getline(stream, cell, '|');) {
      const auto first = cell.find_first_not_of(' ');
      const auto last = cell.find_last_not_of(' ');
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    }
    if (cells.size() < 4) continue;
    const std::string name = cells[0].substr(1, cells[0].find('`', 1) - 1);
    rows[name] = {cells[1], cells[2], cells[3]};
  }
  return rows;
}

// A number as the docs write it: "2 000 000", "1e-3", "0.25"; nullopt if
// the text does not start with one.
std::optional<double> DocsNumber(const std::string& text) {
  static const std::regex number(R"(^-?[0-9]+(?: [0-9]{3})*(?:\.[0-9]+)?(?:e[-+]?[0-9]+)?)");
  std::smatch match;
  if (!std::regex_search(text, match, number)) return std::nullopt;
  std::string digits = match.str();
  std::erase(digits, ' ');
  return std::stod(digits);
}

// The default of a row as the API writes it.
std::optional<double> ApiDefault(const GyratoryProtoField& row) {
  const core::GyratorySpec defaults;
  const std::optional<double> si = CoreValue(row, defaults);
  if (!si) return std::nullopt;
  if (row.to_si == kPerMeanDiameter)
    return *si == 0.0 ? row.zero_means_d : *si / defaults.mean_diameter;
  return *si / row.to_si;
}

void ExpectClose(double docs, double table, const std::string& what) {
  EXPECT_NEAR(docs, table, 1e-9 * std::max(1.0, std::abs(table))) << what;
}

TEST(SpecTableTest, TheDocsGyratoryTableStatesTheTablesUnitsDefaultsAndRanges) {
  const std::map<std::string, DocsRow> docs = DocsGyratoryTable();
  ASSERT_GT(docs.size(), 30u) << "docs/spec.md's GyratoryScene table not found";
  for (const GyratoryProtoField& row : GyratoryProtoFields()) {
    const auto found = docs.find(row.proto);
    ASSERT_NE(found, docs.end()) << row.proto << " is not in docs/spec.md";
    const DocsRow& d = found->second;
    const std::string where = std::string(row.proto) + " in docs/spec.md";

    // Unit.
    if (IsFlag(row)) {
      EXPECT_EQ(d.unit, "bool") << where;
    } else if (std::strcmp(row.proto, "seed") == 0) {
      EXPECT_EQ(d.unit, "integer (uint64)") << where;
    } else {
      EXPECT_EQ(d.unit, row.unit) << where;
    }

    // Default: core's, in the API's unit; a text where core resolves it
    // from something else (the material's friction, tau_i).
    const std::optional<double> api_default = ApiDefault(row);
    if (IsFlag(row)) {
      EXPECT_EQ(d.default_text, *api_default != 0.0 ? "true" : "false") << where;
    } else if (!api_default || *api_default < 0.0) {
      EXPECT_FALSE(DocsNumber(d.default_text)) << where << ": " << d.default_text;
    } else {
      const std::optional<double> stated = DocsNumber(d.default_text);
      ASSERT_TRUE(stated) << where << ": " << d.default_text;
      ExpectClose(*stated, *api_default, where + " default");
    }

    // Allowed: core's rule, in the API's unit; a bound that depends on
    // other fields (skin <= 10 d) is stated in words and not compared.
    const core::GyratoryFieldRule* rule = core::FindGyratoryFieldRule(row.core);
    if (rule == nullptr || rule->lo_of != nullptr) continue;
    const double scale = row.to_si == kPerMeanDiameter ? 1.0 : 1.0 / row.to_si;
    const std::string& allowed = d.allowed;
    const std::string closed = "≥ ";
    const std::string open = "> ";
    const std::size_t and_at = allowed.find(" and ≤ ");
    const std::size_t to_at = allowed.find(" to ");
    std::optional<double> lo;
    std::optional<double> hi;
    bool open_low = false;
    if (and_at != std::string::npos &&
        (allowed.rfind(closed, 0) == 0 || allowed.rfind(open, 0) == 0)) {
      open_low = allowed.rfind(open, 0) == 0;
      lo = DocsNumber(allowed.substr(open_low ? open.size() : closed.size()));
      hi = DocsNumber(allowed.substr(and_at + std::string(" and ≤ ").size()));
    } else if (to_at != std::string::npos) {
      lo = DocsNumber(allowed);
      hi = DocsNumber(allowed.substr(to_at + 4));
    }
    ASSERT_TRUE(lo) << where << ": cannot read the allowed range '" << allowed << "'";
    EXPECT_EQ(open_low, rule->open_low) << where << ": " << allowed;
    ExpectClose(*lo, rule->lo * scale, where + " lower bound");
    // A bound that depends on other fields (skin <= 10 d) is stated in words.
    if (rule->hi_of == nullptr) {
      ASSERT_TRUE(hi) << where << ": " << allowed;
      ExpectClose(*hi, rule->hi * scale, where + " upper bound");
    }
  }
}

}  // namespace
}  // namespace gyrocomp::server
