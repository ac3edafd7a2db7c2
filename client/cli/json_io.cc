#include "json_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "errors.h"
#include "io/message_json.h"

namespace gyrocomp::cli {

v1::JobSpec ReadJobSpecFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw UsageError("--spec '" + path + "': " +
                     (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw UsageError("--spec '" + path + "': cannot read it");
  v1::JobSpec spec;
  std::string error;
  // "invalid job spec: ..." as gyrocomp-sim says it.
  if (!message_json::ParseJobSpecJson(text.str(), &spec, &error)) {
    throw UsageError("--spec '" + path + "': " + error);
  }
  return spec;
}

}  // namespace gyrocomp::cli
