// Text for people: numbers, times, job states and a one-line scene summary.
#pragma once

#include <google/protobuf/timestamp.pb.h>

#include <optional>
#include <string>
#include <string_view>

#include "gyrocomp/v1/service.pb.h"

namespace gyrocomp::cli {

// `significant` significant digits, %g style: 0.6123, 1.5e-05.
std::string General(double value, int significant = 4);
// `decimals` digits after the point: 0.6123.
std::string Fixed(double value, int decimals);
// Round-trip exact (%.17g), for CSV and machine-read output.
std::string Exact(double value);

// "QUEUED", "RUNNING", ...
std::string StateName(v1::Job::State state);
// "queued" or "QUEUED" -> the state; nullopt for anything else.
std::optional<v1::Job::State> ParseState(std::string_view name);
bool IsFinal(v1::Job::State state);

// UTC, "2024-05-01 12:00:03Z"; "-" when unset.
std::string FormatTime(const google::protobuf::Timestamp& time);
// Wall-clock durations: "42s", "3m07s", "1h02m".
std::string FormatDuration(double seconds);

// One line for a table: "gyratory N=150 10kPa 100rpm 0cP" or "free scene",
// of what the spec sets (the client restates no default).
std::string SceneSummary(const v1::JobSpec& spec);
// As above for a job, from its effective spec (every default filled in by
// the server); a BASIC listing leaves a free scene's particles out of the
// spec, so N comes from the job's particle_count.
std::string SceneSummary(const v1::Job& job);
// The job's gyratory scene as its run uses it: the server's effective spec,
// or the spec itself from a server that sends none.
const v1::GyratoryScene& EffectiveGyratory(const v1::Job& job);
// The stop criteria: "duration 0.2 s", "5 gyrations", ...
std::string StopSummary(const v1::GyratoryScene& scene);
// "45% phi 0.6012" or "-" before the first sample.
std::string ProgressSummary(const v1::Job& job);

}  // namespace gyrocomp::cli
