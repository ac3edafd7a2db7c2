// What a spec must pass before it is queued: core's validation (every
// violation, named as the JSON names it) and the daemon's limits on the
// job's size, its estimated work and its result (job_cost.h).
#pragma once

#include <cstdint>
#include <thread>
#include <vector>

#include "gyrocomp/v1/service.pb.h"
#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server::daemon {

struct SpecLimits {
  int max_particles = 20000;  // particles per job (gyratory count, or free scene total)
  // Simulated seconds per job, every stage (settle_max_time + tilt_time +
  // stage IV, or the free scene's duration).
  double max_duration_s = 600.0;
  // Estimated particles x time steps per job: about a day of one core at
  // 100 ns a particle-step.
  double max_particle_steps = 1e12;
  // Estimated rows of a job's result (samples and gyration rows, or
  // particle states): about 20 MB of result.
  std::int64_t max_result_rows = 200000;
  // MPI ranks per job (JobSpec.ranks): by default this machine's cores.
  int max_ranks_per_job = DefaultMaxRanksPerJob();

  static int DefaultMaxRanksPerJob() {
    const unsigned cores = std::thread::hardware_concurrency();
    return cores > 0 ? static_cast<int>(cores) : 1;
  }
};

// The job's MPI ranks (JobSpec.ranks, default 1).
inline int JobRanks(const v1::JobSpec& spec) { return spec.has_ranks() ? spec.ranks() : 1; }

// The spec as the server runs it: a gyratory job stopped by
// target_solid_fraction alone (which it may never reach) gets the rest of
// max_duration_s after its preparation as its duration, the bound its
// estimate assumed. Anything else is returned unchanged.
v1::JobSpec AdmittedSpec(const v1::JobSpec& spec, const SpecLimits& limits);

// Throws InvalidArgumentError with every violation, or LimitError naming
// the first limit that a valid spec exceeds.
void CheckJobSpec(const v1::JobSpec& spec, const SpecLimits& limits);

// The number of points of a sweep, from its axes alone (an empty axis
// keeps the base's value: one point), so a huge sweep is refused before any
// point is built.
double SweepPointCount(const v1::SweepSpec& sweep);

// The sweep's points: a copy of the base per combination, pressure
// outermost, then speed, then viscosity. Throws InvalidArgumentError if the
// base is not a gyratory scene; each point is then checked by CheckJobSpec.
std::vector<v1::JobSpec> SweepPoints(const v1::SweepSpec& sweep);

}  // namespace gyrocomp::server::daemon
