// Choice of the time step (docs/physics.md section 8): a fraction of the Rayleigh
// time of the smallest sphere, bounded by the Hertz contact duration at the
// scene's characteristic impact speed (sphere-sphere and sphere-wall) and
// under its load, and by the explicit-damping limit of lubrication.
#pragma once

#include <string>
#include <vector>

#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/material.h"

namespace gyrocomp::core {

// t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766).
double RayleighTime(double radius, const Material& m);

// Duration and peak overlap of an undamped Hertz impact at speed v.
double HertzContactDuration(double effective_youngs, double effective_radius,
                            double effective_mass, double speed);
double HertzPeakOverlap(double effective_youngs, double effective_radius,
                        double effective_mass, double speed);

// A wall as the impact bound sees it: its material, or rigid (E* of the
// particle alone, walls.h).
struct WallStepInput {
  Material material;
  bool rigid = false;
};

struct TimeStepInputs {
  double min_radius = 0.0;         // smallest sphere
  std::vector<Material> materials; // those of the particles
  std::vector<WallStepInput> walls;  // none: only sphere-sphere impacts bound the step
  double rayleigh_fraction = 0.15; // f
  double impact_speed = 1.0;       // characteristic relative speed, m/s
  double contact_force = 0.0;      // characteristic static contact force, N (0: none)
  LubricationParams lubrication;
  int max_lubricated_neighbours = 12;
};

struct TimeStepLimits {
  double rayleigh = 0.0;     // f t_R(R_min)
  double impact = 0.0;       // Hertz contact duration / StepsPerImpact(e)
  double loaded = 0.0;       // loaded-contact period / kStepsPerContact (inf if no load)
  double lubrication = 0.0;  // 2 m* / sum(c) / 2, with a factor 2 margin (inf if dry)
  double time_step = 0.0;    // the smallest of them
  std::string binding;       // "rayleigh", "impact", "loaded" or "lubrication"
};

// Steps per Hertz contact duration (the loaded bound, and the impact bound
// for e >= kStepsPerContactRestitution): with the dampers fed predicted
// velocities, 40 steps rebound within 1% of e >= 0.45 at any phase of the
// contact's onset within a step (tests/core/restitution_test.cc).
inline constexpr double kStepsPerContact = 40.0;
inline constexpr double kStepsPerContactRestitution = 0.45;

// Steps per Hertz contact duration that an impact with restitution e needs
// to rebound within 1% of e wherever in a step it begins: 40, and below
// e = 0.45 40 (0.45 / e)^0.9 (58 at e = 0.3, 83 at 0.2, 155 at 0.1). Why:
// the damper's force grows as delta^(1/4) from the onset, and the step
// samples that infinite slope at its ends, so the impulse errs by an amount
// that depends on where in the step the onset falls and shrinks only as
// steps^(-1.14); the damper's share of the force, hence the error, grows as
// e falls (README, "The physics and how it is verified").
double StepsPerImpact(double restitution);

// How far a time step set by hand may exceed the automatic one before a run
// refuses it: 2.5x still resolves a contact in 16 steps and gives the same
// curve; at 5x (8 steps) a gyratory run heats up and silently drifts.
inline constexpr double kMaxTimeStepOverAutomatic = 2.5;

TimeStepLimits ChooseTimeStep(const TimeStepInputs& in);

}  // namespace gyrocomp::core
