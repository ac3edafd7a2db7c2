// Measurements over the current state: energies and a contact summary.
// Computed on request (at sampling intervals), never inside the step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

class Simulation;

struct Energies {
  double translational = 0.0;  // sum m v^2 / 2
  double rotational = 0.0;     // sum I w^2 / 2
  double gravitational = 0.0;  // sum -m g . x
  double elastic = 0.0;        // sum of Hertz normal spring energies (pairs and walls)
  double kinetic() const { return translational + rotational; }
  double total() const { return kinetic() + gravitational + elastic; }
};

struct ContactSummary {
  std::int64_t particle_contacts = 0;  // touching pairs
  std::int64_t wall_contacts = 0;      // touching particle-wall pairs
  std::int64_t sliding_contacts = 0;   // at the Coulomb limit (pairs and walls)
  double coordination = 0.0;           // 2 * particle_contacts / N
  double max_overlap_ratio = 0.0;      // largest overlap / R of the smaller sphere
  double mean_normal_force = 0.0;      // over touching pairs, N
  double max_normal_force = 0.0;       // N
};

Energies MeasureEnergies(const Simulation& sim);
// MeasureEnergies in parts, for a scene split over ranks (each rank adds
// its own particles after the ranks before it, so the sums are one rank's):
// the particles [begin, end) (kinetic and gravitational), and with them the
// touching pairs in their rows, added to `sum`; and per wall, in order, the
// elastic energies of its contacts with those particles (MeasureEnergies
// adds them after every pair).
void AddParticleEnergies(const Simulation& sim, std::size_t begin, std::size_t end, Energies& sum);
void AddParticleAndPairEnergies(const Simulation& sim, std::size_t begin, std::size_t end,
                                Energies& sum);
std::vector<std::vector<double>> WallContactEnergies(const Simulation& sim, std::size_t begin,
                                                     std::size_t end);
// The elastic normal force k_n delta^(3/2) of every touching particle pair, N.
std::vector<double> ContactNormalForces(const Simulation& sim);
ContactSummary SummarizeContacts(const Simulation& sim);

}  // namespace gyrocomp::core
