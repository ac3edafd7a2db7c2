// The JSON form of the API messages (protobuf's JSON mapping with the proto
// field names, snake_case, as in docs/spec.md), from the API alone: one
// parser and printer for the CLI and gyrocomp-sim, so a spec file reads the
// same, and is refused with the same words, through either.
#pragma once

#include <google/protobuf/message.h>

#include <string>
#include <string_view>

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::message_json {

// Parses `json` into `message`. Unknown fields are errors (a misspelt field
// must not silently take its default). On failure returns false and sets
// `error` to protobuf's description, which names the field path (or, for a
// syntax error, quotes the text around it on a second line).
bool ParseJson(std::string_view json, google::protobuf::Message* message, std::string* error);

// Parses a job spec and checks that it names a scene; errors start with
// "invalid job spec: ".
bool ParseJobSpecJson(std::string_view json, v1::JobSpec* spec, std::string* error);

struct PrintOptions {
  bool pretty = true;  // indented, ending in a newline; otherwise one line (one object a line)
  // Zero scalars and empty lists too, so a result reads the same whether a
  // value happens to be zero or not; otherwise only what is set (a spec as
  // written). Unset messages and unset `optional` fields are omitted either way.
  bool all_fields = true;
};

// Throws std::runtime_error if protobuf cannot print it (invalid UTF-8 in a
// string field: a bug, not an input error).
std::string PrintJson(const google::protobuf::Message& message, PrintOptions options = {});

}  // namespace gyrocomp::message_json
