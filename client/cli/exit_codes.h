// The exit codes of gyrocomp: a contract with scripts, listed in every
// --help footer and in docs/cli.md. Keep the numbers stable.
#pragma once

namespace gyrocomp::cli {

enum ExitCode : int {
  kOk = 0,
  kError = 1,         // anything else: an unexpected server error, a file that cannot be written
  kJobFailed = 2,     // the job (or a sweep point) FAILED; its failure_reason is printed
  kJobCancelled = 3,  // the job (or a sweep point) was CANCELLED
  kNotFound = 4,      // no such job or sweep (NOT_FOUND)
  kRefused = 5,       // the server refused the request: INVALID_ARGUMENT, RESOURCE_EXHAUSTED,
                      // FAILED_PRECONDITION, UNAUTHENTICATED, PERMISSION_DENIED, ALREADY_EXISTS
  kUsage = 64,        // bad command line: flags, units, or the --spec file (sysexits' EX_USAGE)
  kUnavailable = 69,  // no daemon answered: connection refused, timeout, TLS failure,
                      // or a watch that could not reconnect in time (sysexits' EX_UNAVAILABLE)
};

inline constexpr const char* kExitCodesHelp =
    "Exit codes:\n"
    "  0   ok (for watch and submit --watch: the job SUCCEEDED)\n"
    "  1   another error (an unexpected server error, a file that cannot be written)\n"
    "  2   the job FAILED (its reason is printed on stderr)\n"
    "  3   the job was CANCELLED\n"
    "  4   not found: no such job or sweep\n"
    "  5   refused by the server: invalid spec (the message names the field and its\n"
    "      range), a limit (RESOURCE_EXHAUSTED), a job in the wrong state\n"
    "      (FAILED_PRECONDITION), or a missing or wrong token (UNAUTHENTICATED)\n"
    "  64  bad command line: unknown flag, bad unit or value, unreadable or invalid --spec\n"
    "  69  unavailable: no daemon at the address, timeout, or TLS failure\n"
    "Errors go to stderr as one line: \"gyrocomp: error: <what>\".\n"
    "Environment: GYROCOMP_ADDRESS (default 127.0.0.1:50051), GYROCOMP_TOKEN.\n"
    "Docs: docs/cli.md, docs/spec.md.";

}  // namespace gyrocomp::cli
