// Following a job to its end over WatchJob: a progress bar (or one JSON
// event per line), and when the stream breaks (a daemon restart) a
// reconnect with back-off that resumes from the next sample index, so no
// sample is missed or repeated.
#pragma once

#include <string>

#include "connection.h"
#include "exit_codes.h"

namespace gyrocomp::cli {

struct WatchOptions {
  double reconnect_timeout_s = 60;  // give up after this long without the daemon
  bool json = false;                // one JobEvent per line on stdout instead of the bar
  bool quiet = false;               // nothing on stdout; the exit code tells
};

// Watches until the job's final state: kOk (SUCCEEDED), kJobFailed (its
// reason on stderr), kJobCancelled. Throws CliError when the daemon cannot
// be reached at all, the job does not exist, or reconnecting timed out.
ExitCode WatchJob(Connection& connection, const std::string& job_id, const WatchOptions& options);

}  // namespace gyrocomp::cli
