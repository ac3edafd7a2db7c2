#include "io/message_json.h"

#include <google/protobuf/util/json_util.h>

#include <stdexcept>

namespace gyrocomp::message_json {

bool ParseJson(std::string_view json, google::protobuf::Message* message, std::string* error) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (status.ok()) return true;
  // Protobuf's message names the field path, e.g. "(free_scene.particles[0])
  // positon: Cannot find field.", or quotes the text around a syntax error.
  *error = std::string(status.message());
  return false;
}

bool ParseJobSpecJson(std::string_view json, v1::JobSpec* spec, std::string* error) {
  if (!ParseJson(json, spec, error)) {
    *error = "invalid job spec: " + *error;
    return false;
  }
  if (spec->scene_case() == v1::JobSpec::SCENE_NOT_SET) {
    *error =
        "invalid job spec: it sets no scene (expected a \"free_scene\" or a \"gyratory\" object)";
    return false;
  }
  return true;
}

std::string PrintJson(const google::protobuf::Message& message, PrintOptions options) {
  google::protobuf::util::JsonPrintOptions print;
  print.add_whitespace = options.pretty;
  print.preserve_proto_field_names = true;
  print.always_print_primitive_fields = options.all_fields;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, print);
  if (!status.ok()) {
    throw std::runtime_error("cannot print " + message.GetDescriptor()->full_name() +
                             " as JSON: " + std::string(status.message()));
  }
  if (!options.pretty && !json.empty() && json.back() == '\n') json.pop_back();
  if (options.pretty && (json.empty() || json.back() != '\n')) json += '\n';
  return json;
}

}  // namespace gyrocomp::message_json
