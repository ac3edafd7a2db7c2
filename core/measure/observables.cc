#include "gyrocomp/core/observables.h"

#include <algorithm>
#include <cmath>

#include "gyrocomp/core/hertz_mindlin.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

// Visits the touching pairs in the rows of particles [begin, end), then
// (ForEachWallContact) each wall's contacts with those particles, each with
// its overlap, effective modulus and radius, and whether it is a wall
// contact.
template <typename Visit>
void ForEachPairContact(const Simulation& sim, std::size_t begin, std::size_t end, Visit&& visit) {
  const Particles& p = sim.particles();
  const NeighborList& list = sim.neighbor_list();
  for (std::size_t i = begin; i < end; ++i) {
    for (std::uint32_t k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k) {
      const std::size_t j = list.partners()[k];
      const double rsum = p.radius[i] + p.radius[j];
      const double overlap = rsum - Norm(p.position[i] - p.position[j]);
      if (overlap <= 0.0) continue;
      const double r_star = p.radius[i] * p.radius[j] / rsum;
      visit(overlap, std::min(p.radius[i], p.radius[j]), r_star,
            sim.PairParams(p.material[i], p.material[j]), false);
    }
  }
}
template <typename Visit>
void ForEachWallContact(const Simulation& sim, std::size_t w, std::size_t begin, std::size_t end,
                        Visit&& visit) {
  const Particles& p = sim.particles();
  for (std::size_t i = begin; i < end; ++i) {
    const WallContact c = SphereWallContact(sim.walls()[w], p.position[i], p.radius[i]);
    if (c.overlap <= 0.0) continue;
    visit(c.overlap, p.radius[i], p.radius[i], sim.WallParams(p.material[i], w), true);
  }
}
template <typename Visit>
void ForEachContact(const Simulation& sim, Visit&& visit) {
  const std::size_t n = sim.particles().size();
  ForEachPairContact(sim, 0, n, visit);
  for (std::size_t w = 0; w < sim.walls().size(); ++w) ForEachWallContact(sim, w, 0, n, visit);
}

}  // namespace

void AddParticleEnergies(const Simulation& sim, std::size_t begin, std::size_t end, Energies& e) {
  const Particles& p = sim.particles();
  const Vec3 g = sim.config().gravity;
  for (std::size_t i = begin; i < end; ++i) {
    const double m = p.Mass(i);
    e.translational += 0.5 * m * SquaredNorm(p.velocity[i]);
    e.rotational += 0.5 / p.inv_inertia[i] * SquaredNorm(p.angular_velocity[i]);
    e.gravitational -= m * Dot(g, p.position[i]);
  }
}

void AddParticleAndPairEnergies(const Simulation& sim, std::size_t begin, std::size_t end,
                                Energies& e) {
  AddParticleEnergies(sim, begin, end, e);
  ForEachPairContact(sim, begin, end, [&](double overlap, double, double r_star,
                                          const HertzMindlinParams& params, bool) {
    e.elastic += HertzNormalEnergy(params.effective_youngs, r_star, overlap);
  });
}

std::vector<std::vector<double>> WallContactEnergies(const Simulation& sim, std::size_t begin,
                                                     std::size_t end) {
  std::vector<std::vector<double>> energies(sim.walls().size());
  for (std::size_t w = 0; w < energies.size(); ++w) {
    ForEachWallContact(sim, w, begin, end, [&](double overlap, double, double r_star,
                                               const HertzMindlinParams& params, bool) {
      energies[w].push_back(HertzNormalEnergy(params.effective_youngs, r_star, overlap));
    });
  }
  return energies;
}

Energies MeasureEnergies(const Simulation& sim) {
  const std::size_t n = sim.particles().size();
  Energies e;
  AddParticleAndPairEnergies(sim, 0, n, e);
  for (const std::vector<double>& wall : WallContactEnergies(sim, 0, n)) {
    for (const double term : wall) e.elastic += term;
  }
  return e;
}

std::vector<double> ContactNormalForces(const Simulation& sim) {
  std::vector<double> forces;
  ForEachContact(sim, [&](double overlap, double, double r_star, const HertzMindlinParams& params,
                          bool wall) {
    if (wall) return;
    forces.push_back(HertzNormalStiffness(params.effective_youngs, r_star) * overlap *
                     std::sqrt(overlap));
  });
  return forces;
}

ContactSummary SummarizeContacts(const Simulation& sim) {
  ContactSummary s;
  double force_sum = 0.0;
  ForEachContact(sim, [&](double overlap, double r_min, double r_star,
                          const HertzMindlinParams& params, bool wall) {
    if (wall) {
      ++s.wall_contacts;
    } else {
      ++s.particle_contacts;
      const double f = HertzNormalStiffness(params.effective_youngs, r_star) * overlap *
                       std::sqrt(overlap);
      force_sum += f;
      s.max_normal_force = std::max(s.max_normal_force, f);
    }
    s.max_overlap_ratio = std::max(s.max_overlap_ratio, overlap / r_min);
  });
  const auto n = static_cast<double>(sim.particles().size());
  if (n > 0) s.coordination = 2.0 * static_cast<double>(s.particle_contacts) / n;
  if (s.particle_contacts > 0) force_sum /= static_cast<double>(s.particle_contacts);
  s.mean_normal_force = force_sum;
  s.sliding_contacts = sim.sliding_contacts();
  return s;
}

}  // namespace gyrocomp::core
