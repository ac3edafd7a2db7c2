// Job spec files for --spec: read, parsed strictly (proto/io/message_json.h,
// the parser gyrocomp-sim uses) and refused with the file's name.
#pragma once

#include <string>

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::cli {

// Reads a JobSpec JSON file; throws CliError(kUsage) naming the file and
// the problem (unreadable, bad JSON, unknown field, no scene).
v1::JobSpec ReadJobSpecFile(const std::string& path);

}  // namespace gyrocomp::cli
