// Errors of a command: an exit code and one line for stderr. gRPC statuses
// are translated to exit codes here, once.
#pragma once

#include <grpcpp/support/status.h>

#include <stdexcept>
#include <string>
#include <string_view>

#include "exit_codes.h"

namespace gyrocomp::cli {

// Thrown by a command; main prints "gyrocomp: error: <what()>" and exits with code().
class CliError : public std::runtime_error {
 public:
  CliError(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

inline CliError UsageError(const std::string& message) { return {kUsage, message}; }

// The exit code for a failed call's status code.
ExitCode ExitCodeFor(grpc::StatusCode code);

// The name of a status code as gRPC spells it ("INVALID_ARGUMENT").
std::string StatusCodeName(grpc::StatusCode code);

// "<what>: <CODE>: <the server's message on one line>", with its exit code.
// The server's message is kept: it names the fields and their ranges.
CliError RpcError(std::string_view what, const grpc::Status& status);

// Joins the lines of a multi-line message with "; " so an error stays one line.
std::string OneLine(std::string_view text);

// Writes "gyrocomp: error: <message>" to stderr.
void PrintError(std::string_view message);
// Writes "gyrocomp: <message>" to stderr (notes that are not errors).
void PrintNote(std::string_view message);

}  // namespace gyrocomp::cli
