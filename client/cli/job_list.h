// ListJobs across pages (AIP-158): follows next_page_token up to a limit.
#pragma once

#include <string>
#include <vector>

#include "connection.h"

namespace gyrocomp::cli {

// Jobs oldest first; `limit` 0: all of them.
std::vector<v1::Job> ListJobs(const Connection& connection, v1::Job::State state,
                              const std::string& sweep_id, int limit);

}  // namespace gyrocomp::cli
