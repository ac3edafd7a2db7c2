#include "json_io.h"

#include <google/protobuf/util/json_util.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "errors.h"

namespace gyrocomp::cli {

bool ParseJson(std::string_view json, google::protobuf::Message* message, std::string* error) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (status.ok()) return true;
  *error = std::string(status.message());
  return false;
}

std::string PrintJson(const google::protobuf::Message& message, bool pretty, bool all_fields) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = pretty;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = all_fields;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) {
    throw CliError(kError, "cannot print " + message.GetDescriptor()->full_name() +
                               " as JSON: " + std::string(status.message()));
  }
  if (!pretty && !json.empty() && json.back() == '\n') json.pop_back();
  if (pretty && (json.empty() || json.back() != '\n')) json += '\n';
  return json;
}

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
  if (!ParseJson(text.str(), &spec, &error)) {
    throw UsageError("--spec '" + path + "': invalid job spec: " + error);
  }
  if (spec.scene_case() == v1::JobSpec::SCENE_NOT_SET) {
    throw UsageError("--spec '" + path +
                     "': invalid job spec: it sets no scene (expected a \"free_scene\" or a "
                     "\"gyratory\" object)");
  }
  return spec;
}

}  // namespace gyrocomp::cli
