#include "watch.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <limits>
#include <optional>
#include <thread>

#include "command.h"
#include "errors.h"
#include "format.h"
#include "io/message_json.h"
#include "progress_bar.h"

namespace gyrocomp::cli {
namespace {

double MonotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A broken stream rather than an answer: the daemon went away, restarted or
// shut down (its in-flight calls are cancelled).
bool Retryable(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::CANCELLED ||
         code == grpc::StatusCode::ABORTED || code == grpc::StatusCode::DEADLINE_EXCEEDED ||
         code == grpc::StatusCode::INTERNAL || code == grpc::StatusCode::OK;
}

// What the watcher knows so far.
struct Watched {
  std::optional<v1::Job> job;  // the latest snapshot
  std::optional<v1::Job::State> final_state;
  std::string failure_reason;
  std::int64_t next_sample = 0;
  ProgressView last{};
  bool have_sample = false;
};

class Watcher {
 public:
  Watcher(Connection& connection, const std::string& job_id, const WatchOptions& options)
      : connection_(connection),
        job_id_(job_id),
        options_(options),
        bar_(std::cout, StdoutIsTerminal(), MonotonicSeconds) {}

  ExitCode Run() {
    bool reached = false;    // some stream delivered an event
    double lost_since = -1;  // when the current outage began
    double backoff = 0.2;
    grpc::Status last_error;
    while (!state_.final_state) {
      bool got_event = false;
      const grpc::Status status = Stream(&got_event, lost_since >= 0);
      if (got_event) {
        reached = true;
        lost_since = -1;
        backoff = 0.2;
      }
      if (state_.final_state) break;
      if (!Retryable(status.error_code())) throw RpcError("cannot watch job " + job_id_, status);
      if (!reached) {
        // Never reached the daemon: a wrong address, not a restart.
        throw CliError(kUnavailable,
                       std::string(RpcError("cannot watch job " + job_id_, status).what()) +
                           " (is gyrocompd running at " + connection_.address() + "?)");
      }
      if (!status.ok()) last_error = status;
      const double now = MonotonicSeconds();
      if (lost_since < 0) {
        lost_since = now;
        Note("connection lost (" + StatusCodeName(status.error_code()) +
             "); reconnecting for up to " + General(options_.reconnect_timeout_s) +
             " s, resuming at sample " + std::to_string(state_.next_sample));
      } else if (now - lost_since > options_.reconnect_timeout_s) {
        throw CliError(kUnavailable, "gave up watching job " + job_id_ + ": no daemon at " +
                                         connection_.address() + " for " +
                                         General(options_.reconnect_timeout_s) +
                                         " s (--reconnect-timeout); last " +
                                         StatusCodeName(last_error.error_code()) + ": " +
                                         OneLine(last_error.error_message()));
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(backoff));
      backoff = std::min(backoff * 2, 2.0);
      // Lets the channel finish a reconnect before the next attempt.
      const double left = options_.reconnect_timeout_s - (MonotonicSeconds() - lost_since);
      connection_.channel().WaitForConnected(
          std::chrono::system_clock::now() +
          std::chrono::duration_cast<std::chrono::system_clock::duration>(
              std::chrono::duration<double>(std::clamp(left, 0.0, 2.0))));
    }
    bar_.Finish();
    return Report();
  }

 private:
  // One WatchJob stream from next_sample until it ends; returns its status.
  grpc::Status Stream(bool* got_event, bool resuming) {
    grpc::ClientContext context;
    connection_.Prepare(&context, /*unary=*/false);
    v1::WatchJobRequest request;
    request.set_job_id(job_id_);
    request.set_from_sample(state_.next_sample);
    auto reader = connection_.stub().WatchJob(&context, request);
    v1::JobEvent event;
    while (reader->Read(&event)) {
      if (!*got_event && resuming) {
        Note("reconnected; resuming at sample " + std::to_string(state_.next_sample));
      }
      *got_event = true;
      if (options_.json) {
        std::cout << message_json::PrintJson(event, {.pretty = false}) << "\n" << std::flush;
      }
      Handle(event);
    }
    return reader->Finish();
  }

  void Handle(const v1::JobEvent& event) {
    switch (event.event_case()) {
      case v1::JobEvent::kJob: {
        const bool first = !state_.job;
        state_.job = event.job();
        if (first) {
          Progress("job " + job_id_ + " (" + SceneSummary(event.job()) +
                   "): " + StateName(event.job().state()));
        }
        if (IsFinal(event.job().state())) {
          state_.final_state = event.job().state();
          state_.failure_reason = event.job().failure_reason();
        }
        break;
      }
      case v1::JobEvent::kSample: {
        const v1::ProgressSample& s = event.sample();
        state_.next_sample = std::max(state_.next_sample, s.index() + 1);
        state_.last = {s.fraction_done(), s.sample().solid_fraction(), s.sample().gyrations(),
                       s.sample().t(),
                       s.sample().has_core_solid_fraction()
                           ? s.sample().core_solid_fraction()
                           : std::numeric_limits<double>::quiet_NaN()};
        state_.have_sample = true;
        if (!options_.json && !options_.quiet) bar_.Update(state_.last);
        break;
      }
      case v1::JobEvent::kStateChange: {
        const v1::StateChange& change = event.state_change();
        if (IsFinal(change.state())) {
          state_.final_state = change.state();
          state_.failure_reason = change.failure_reason();
        } else {
          Progress("job " + job_id_ + ": " + StateName(change.state()));
        }
        break;
      }
      case v1::JobEvent::EVENT_NOT_SET:
        break;
    }
  }

  // A line on stdout beside the bar (not with --json or --quiet).
  void Progress(const std::string& line) {
    if (!options_.json && !options_.quiet) bar_.Note(line);
  }
  // Reconnection notes: beside the bar, or on stderr when stdout is for data.
  void Note(const std::string& line) {
    if (!options_.json && !options_.quiet) {
      bar_.Note(line);
    } else {
      PrintNote(line);
    }
  }

  ExitCode Report() {
    const v1::Job::State state = *state_.final_state;
    if (state == v1::Job::SUCCEEDED) {
      if (!options_.json && !options_.quiet) {
        std::string line = "job " + job_id_ + " SUCCEEDED";
        if (state_.have_sample) {
          line += ": phi " + Fixed(state_.last.solid_fraction, 4) + " after " +
                  Fixed(state_.last.gyrations, 3) + " gyrations (t = " + General(state_.last.t) +
                  " s)";
        }
        std::cout << line << "\n" << std::flush;
      }
      return kOk;
    }
    const std::string reason = state_.failure_reason.empty() ? "" : ": " + state_.failure_reason;
    PrintError("job " + job_id_ + " " + StateName(state) + reason);
    return state == v1::Job::FAILED ? kJobFailed : kJobCancelled;
  }

  Connection& connection_;
  const std::string job_id_;
  const WatchOptions options_;
  ProgressBar bar_;
  Watched state_;
};

}  // namespace

ExitCode WatchJob(Connection& connection, const std::string& job_id, const WatchOptions& options) {
  return Watcher(connection, job_id, options).Run();
}

void AddWatchCommand(CLI::App& app, GlobalOptions& global, CommandSet& commands) {
  CLI::App* watch = app.add_subcommand("watch", "Follow a job to its end with a progress bar");
  auto id = std::make_shared<std::string>();
  auto options = std::make_shared<WatchOptions>();
  watch->add_option("ID", *id, "The job id")->required();
  watch
      ->add_option("--reconnect-timeout", options->reconnect_timeout_s,
                   "Seconds to keep reconnecting when the daemon goes away (e.g. a restart)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  watch->add_flag("--json", options->json,
                  "Print every event (job snapshot, samples, state changes) as one JSON line");
  watch->footer(
      "On a terminal the progress line is redrawn in place; otherwise a line is printed\n"
      "every 10% of the run. The exit code is the job's outcome: 0 SUCCEEDED, 2 FAILED,\n"
      "3 CANCELLED (69 if the daemon stayed away longer than --reconnect-timeout).\n"
      "Examples:\n"
      "  gyrocomp watch 6f1c0e2a\n"
      "  gyrocomp watch 6f1c0e2a --json > events.jsonl\n"
      "  gyrocomp --quiet watch 6f1c0e2a && echo done");
  commands.Add(watch, [&global, id, options] {
    Connection connection(global.connection);
    WatchOptions effective = *options;
    effective.quiet = global.quiet;
    return static_cast<int>(WatchJob(connection, *id, effective));
  });
}

}  // namespace gyrocomp::cli
