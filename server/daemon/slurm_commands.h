// Slurm's own commands, run as child processes: sbatch, squeue, scancel.
// gyrocompd schedules nothing itself; it asks Slurm for workers and reads
// back what Slurm did with them. ParseSqueue is pure, for its unit test.
#pragma once

#include <string>
#include <vector>

namespace gyrocomp::server::daemon {

struct CommandResult {
  int exit_code = -1;  // -1: could not be started; 124: ran past its timeout and was killed
  std::string out;
  std::string err;
};

// Runs argv[0] (looked up in PATH) with its arguments, no shell, and waits
// up to timeout_s. stdout and stderr are captured (each up to 1 MiB).
CommandResult RunCommand(const std::vector<std::string>& argv, double timeout_s = 30);

// One line of `squeue --format=%i|%T|%r|%N|%k`.
struct SlurmJob {
  std::string id;
  std::string state;   // PENDING, RUNNING, COMPLETED, TIMEOUT, NODE_FAIL, PREEMPTED, ...
  std::string reason;  // why it pends (Resources, Priority) or "None"
  std::string nodes;   // where it runs; empty while PENDING
  // The MPI ranks of its worker: "gyrocomp-ranks=N" in the job's comment
  // (sbatch --comment), 1 without one.
  int ranks = 1;
};

inline constexpr const char* kSqueueFormat = "%i|%T|%r|%N|%k";
// The sbatch --comment that marks a worker job of `ranks` MPI ranks.
std::string RanksComment(int ranks);
std::vector<SlurmJob> ParseSqueue(const std::string& text);

// A job that still holds (or waits for) a node: its worker may yet call.
bool SlurmJobActive(const std::string& state);

}  // namespace gyrocomp::server::daemon
