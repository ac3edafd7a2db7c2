// What a job will cost, estimated from its spec before it is queued: the
// simulated time, the time step the run will choose, the particle-steps
// that follow, and the rows of its result. Admission (spec_check.h) refuses
// a job whose estimate exceeds the server's limits, so a small request
// cannot buy an endless run (a time_step of 1e-300) or an unbounded result.
//
// The time steps come from core's own ChooseTimeStep with the inputs the run
// will give it (the fall through the fill in stages I-III, the loaded
// contacts and the fluid in stage IV; gyratory_scene.cc, free_scene.cc).
// The estimate bounds a run from above: settling is counted to
// settle_max_time, and the fall from the tallest fill the run may retry.
#pragma once

#include <string>

#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"

namespace gyrocomp::server::daemon {

struct JobCost {
  double particles = 0;
  // Simulated seconds, every stage (gyratory: settle_max_time + tilt_time +
  // stage IV), and the part of it in stage IV (the free scene's duration).
  double simulated_time = 0;
  double main_stage_time = 0;
  double time_step = 0;              // s, of stage IV (the free scene's step)
  double preparation_time_step = 0;  // s, of stages I-III (gyratory only)
  double steps = 0;                  // time steps, every stage
  double particle_steps = 0;         // particles x steps
  double result_rows = 0;            // samples and gyration rows, or particle states
};

// `stage_four_cap`: the stage IV time assumed for a job stopped by
// target_solid_fraction alone (the server gives such a job this duration).
// The spec must be valid (core::ValidateGyratory).
JobCost EstimateGyratoryCost(const core::GyratorySpec& spec, double stage_four_cap);

// The spec must be valid (core::ValidateFreeScene).
JobCost EstimateFreeSceneCost(const core::FreeSceneSpec& spec);

}  // namespace gyrocomp::server::daemon
