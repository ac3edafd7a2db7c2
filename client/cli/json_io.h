// The JSON form of the API messages (protobuf's JSON mapping, snake_case
// names as in docs/spec.md): strict parsing (an unknown field is an error)
// and printing for --json.
#pragma once

#include <google/protobuf/message.h>

#include <string>
#include <string_view>

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::cli {

// false with `error` set (protobuf's message names the field) on bad JSON or an unknown field.
bool ParseJson(std::string_view json, google::protobuf::Message* message, std::string* error);

// Proto field names; `pretty`: indented, otherwise one line (for one JSON
// object per line); `all_fields`: zeros and empty lists too (what a reader of
// --json output expects), otherwise only what is set (a spec as written).
std::string PrintJson(const google::protobuf::Message& message, bool pretty = true,
                      bool all_fields = true);

// Reads a JobSpec JSON file; throws CliError(kUsage) naming the file and
// the problem (unreadable, bad JSON, unknown field, no scene).
v1::JobSpec ReadJobSpecFile(const std::string& path);

}  // namespace gyrocomp::cli
