#include "daemon/json_config.h"

#include <nlohmann/json.hpp>

namespace gyrocomp::server::daemon {

namespace {

// A scalar as CLI11 wants it: the text a flag would have been given.
std::string AsInput(const nlohmann::json& value, const std::string& key) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number()) return value.dump();
  throw CLI::ConfigError("config file: key \"" + key +
                         "\" must be a string, a number or a boolean (or a list of them)");
}

}  // namespace

std::string JsonConfig::to_config(const CLI::App* app, bool default_also, bool, std::string) const {
  nlohmann::json out = nlohmann::json::object();
  for (const CLI::Option* option : app->get_options()) {
    if (option->get_lnames().empty() || !option->get_configurable()) continue;
    const std::string& name = option->get_lnames().front();
    if (option->count() > 0) {
      out[name] = option->as<std::string>();
    } else if (default_also && !option->get_default_str().empty()) {
      out[name] = option->get_default_str();
    }
  }
  return out.dump(2) + "\n";
}

std::vector<CLI::ConfigItem> JsonConfig::from_config(std::istream& input) const {
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(input);
  } catch (const nlohmann::json::parse_error& e) {
    throw CLI::ConfigError(std::string("config file is not valid JSON: ") + e.what());
  }
  if (!document.is_object()) {
    throw CLI::ConfigError("config file must hold a JSON object of flag names and values");
  }
  std::vector<CLI::ConfigItem> parsed;
  for (const auto& [key, value] : document.items()) {
    const CLI::Option* option = app_.get_option_no_throw("--" + key);
    if (option == nullptr || !option->get_configurable() || key == "help") {
      throw CLI::ConfigError("config file: unknown key \"" + key +
                             "\" (keys are the long flag names without the dashes; see --help)");
    }
    CLI::ConfigItem item;
    item.name = key;
    if (value.is_array()) {
      for (const nlohmann::json& element : value) item.inputs.push_back(AsInput(element, key));
    } else {
      item.inputs.push_back(AsInput(value, key));
    }
    parsed.push_back(std::move(item));
  }
  return parsed;
}

}  // namespace gyrocomp::server::daemon
