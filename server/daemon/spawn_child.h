// Starts a program as gyrocompd's child. gyrocompd blocks SIGTERM and SIGINT
// in every thread to sigwait them: the child must not inherit that mask.
#pragma once

#include <spawn.h>
#include <sys/types.h>

#include <string>
#include <vector>

namespace gyrocomp::server::daemon {

// Runs argv (argv[0] looked up in PATH) with `actions` (destroyed here) and
// an empty signal mask; in a process group of its own if asked. Returns 0
// and sets *pid, or posix_spawnp's error.
int SpawnChild(const std::vector<std::string>& argv, posix_spawn_file_actions_t& actions,
               bool own_process_group, pid_t* pid);

}  // namespace gyrocomp::server::daemon
