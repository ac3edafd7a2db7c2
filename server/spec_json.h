// The JSON form of the API messages: protobuf's JSON mapping with the proto
// field names (snake_case), as in docs/spec.md.
#pragma once

#include <google/protobuf/message.h>

#include <string>
#include <string_view>

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server {

// Parses `json` into `message`. Unknown fields are errors (a misspelt field
// must not silently take its default). On failure returns false and sets
// `error` to protobuf's description, which names the field path (or, for a
// syntax error, quotes the text around it on a second line).
bool ParseJson(std::string_view json, google::protobuf::Message* message, std::string* error);

// Parses a job spec and checks that it names a scene; errors start with
// "invalid job spec: ".
bool ParseJobSpecJson(std::string_view json, v1::JobSpec* spec, std::string* error);

// Indented JSON with the proto field names. Zero scalars are printed too, so
// a result reads the same whether a value happens to be zero or not; unset
// messages (e.g. a result's failure) and unset `optional` fields are omitted.
// Throws std::runtime_error if protobuf cannot print it (invalid UTF-8).
std::string PrintJson(const google::protobuf::Message& message);

}  // namespace gyrocomp::server
