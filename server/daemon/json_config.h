// gyrocompd's --config file: a JSON object whose keys are the long flag
// names without the dashes, e.g. {"listen": "0.0.0.0:50051", "workers": 4}.
// A CLI11 config formatter, so CLI11 applies the file: flags given on the
// command line win over it. A key that names no flag is an error naming the
// key (a typo must not silently fall back to a default, say a public port).
#pragma once

#include <CLI/CLI.hpp>
#include <istream>
#include <string>
#include <vector>

namespace gyrocomp::server::daemon {

class JsonConfig final : public CLI::Config {
 public:
  // `app` supplies the known keys; it must outlive this formatter.
  explicit JsonConfig(const CLI::App& app) : app_(app) {}

  // The options' current values as a JSON object (for --help-style dumps).
  std::string to_config(const CLI::App* app, bool default_also, bool write_description,
                        std::string prefix) const override;
  // Throws CLI::ConfigError for malformed JSON, a non-object, a nested
  // object, or an unknown key.
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override;

 private:
  const CLI::App& app_;
};

}  // namespace gyrocomp::server::daemon
