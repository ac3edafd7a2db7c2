// The stability checks of docs/physics.md section 8.
#include <cmath>
#include <sstream>
#include <string>

#include "gyrocomp/core/observables.h"
#include "gyrocomp/core/simulation.h"

#include "engine/domain.h"

namespace gyrocomp::core {
namespace {

GuardTrip Trip(const Simulation& sim, const char* guard, double value, double limit,
               std::int64_t particle, const std::string& what) {
  GuardTrip t;
  t.guard = guard;
  t.step = sim.step_count();
  t.time = sim.time();
  t.value = value;
  t.limit = limit;
  t.particle = particle;
  std::ostringstream m;
  m.precision(6);
  m << "guard '" << guard << "' tripped at step " << t.step << " (t = " << t.time
    << " s): " << what << " = " << value << ", limit " << limit;
  if (particle >= 0) m << " (particle " << particle << ")";
  // What usually causes it, so the reader knows what to change.
  if (std::string(guard) == "overlap") {
    m << "; the spheres are too soft for the load (raise stiffness_scale or lower the pressure)"
         " or the time step is too large";
  } else {
    m << "; the time step may be too large for this scene";
  }
  t.message = m.str();
  return t;
}

bool Outside(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  return x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z;
}

}  // namespace

std::optional<GuardTrip> Simulation::CheckGuards() {
  if (domain_) return CheckGuardsSplit();
  const GuardConfig& g = config_.guards;
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!IsFinite(p.position[i]) || !IsFinite(p.velocity[i]) || !IsFinite(p.angular_velocity[i]) ||
        !IsFinite(p.force[i])) {
      return Trip(*this, "non_finite", NAN, 0.0, p.id[i], "a non-finite position, velocity or force");
    }
  }
  for (const Wall& w : walls_.walls()) {
    if (!IsFinite(w.point) || !IsFinite(w.velocity)) {
      return Trip(*this, "non_finite", NAN, 0.0, -1, "a non-finite wall position or velocity");
    }
  }
  if (max_overlap_ratio_ > g.max_overlap_ratio) {
    return Trip(*this, "overlap", max_overlap_ratio_, g.max_overlap_ratio, max_overlap_particle_,
                "largest overlap / radius");
  }
  if (g.domain_check) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (Outside(p.position[i], g.domain_min, g.domain_max)) {
        return Trip(*this, "particle_lost", Norm(p.position[i]), 0.0, p.id[i],
                    "distance from the origin of a particle outside the domain");
      }
    }
  }
  if (!driven() && g.energy_growth_fraction > 0.0 && energy_scale_ > 0.0) {
    const double growth = MeasureEnergies(*this).total() - energy_reference_;
    const double limit = g.energy_growth_fraction * energy_scale_;
    if (growth > limit) {
      return Trip(*this, "energy_growth", growth, limit, -1,
                  "growth of the total energy of an undriven scene (J)");
    }
  }
  if (g.kinetic_energy_limit > 0.0) {
    const double ke = MeasureEnergies(*this).kinetic();
    if (ke > g.kinetic_energy_limit) {
      return Trip(*this, "kinetic_energy", ke, g.kinetic_energy_limit, -1, "kinetic energy (J)");
    }
  }
  return std::nullopt;
}

std::optional<GuardTrip> Simulation::CheckGuardsSplit() {
  const GuardConfig& g = config_.guards;
  DomainState& d = *domain_;
  const Particles& p = particles_;
  // Each rank's first own particle that is not finite, and outside the
  // domain: the first rank's is the first in one rank's order.
  struct Found {
    std::int64_t bad = -1, lost = -1;
    double lost_distance = 0.0;
  } mine;
  for (std::size_t i = d.owned_begin; i < d.owned_end && mine.bad < 0; ++i) {
    if (!IsFinite(p.position[i]) || !IsFinite(p.velocity[i]) || !IsFinite(p.angular_velocity[i]) ||
        !IsFinite(p.force[i])) {
      mine.bad = p.id[i];
    }
  }
  for (std::size_t i = d.owned_begin; g.domain_check && i < d.owned_end && mine.lost < 0; ++i) {
    if (Outside(p.position[i], g.domain_min, g.domain_max)) {
      mine.lost = p.id[i];
      mine.lost_distance = Norm(p.position[i]);
    }
  }
  ByteWriter out;
  out.Put(mine);
  Found first;
  for (const std::string& part : d.comm.AllGather(out.bytes())) {
    ByteReader in(part);
    const Found theirs = in.Get<Found>();
    if (first.bad < 0) first.bad = theirs.bad;
    if (first.lost < 0) {
      first.lost = theirs.lost;
      first.lost_distance = theirs.lost_distance;
    }
  }
  if (first.bad >= 0) {
    return Trip(*this, "non_finite", NAN, 0.0, first.bad, "a non-finite position, velocity or force");
  }
  for (const Wall& w : walls_.walls()) {
    if (!IsFinite(w.point) || !IsFinite(w.velocity)) {
      return Trip(*this, "non_finite", NAN, 0.0, -1, "a non-finite wall position or velocity");
    }
  }
  if (max_overlap_ratio_ > g.max_overlap_ratio) {
    return Trip(*this, "overlap", max_overlap_ratio_, g.max_overlap_ratio, max_overlap_particle_,
                "largest overlap / radius");
  }
  if (first.lost >= 0) {
    return Trip(*this, "particle_lost", first.lost_distance, 0.0, first.lost,
                "distance from the origin of a particle outside the domain");
  }
  if (!driven() && g.energy_growth_fraction > 0.0 && energy_scale_ > 0.0) {
    const double growth = MeasureEnergies(Whole()).total() - energy_reference_;
    const double limit = g.energy_growth_fraction * energy_scale_;
    if (growth > limit) {
      return Trip(*this, "energy_growth", growth, limit, -1,
                  "growth of the total energy of an undriven scene (J)");
    }
  }
  if (g.kinetic_energy_limit > 0.0) {
    // The kinetic energy summed in one rank's order (MeasureEnergies').
    ByteWriter zero;
    zero.Put(Energies{});
    const std::string sum = d.PassAlong(zero.bytes(), [&](const std::string& bytes) {
      ByteReader in(bytes);
      Energies e = in.Get<Energies>();
      for (std::size_t i = d.owned_begin; i < d.owned_end; ++i) {
        const double m = p.Mass(i);
        e.translational += 0.5 * m * SquaredNorm(p.velocity[i]);
        e.rotational += 0.5 / p.inv_inertia[i] * SquaredNorm(p.angular_velocity[i]);
      }
      ByteWriter next;
      next.Put(e);
      return next.Take();
    });
    ByteReader in(sum);
    const double ke = in.Get<Energies>().kinetic();
    if (ke > g.kinetic_energy_limit) {
      return Trip(*this, "kinetic_energy", ke, g.kinetic_energy_limit, -1, "kinetic energy (J)");
    }
  }
  return std::nullopt;
}

}  // namespace gyrocomp::core
