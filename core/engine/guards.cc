// The stability checks of docs/physics.md section 8.
#include <cmath>
#include <functional>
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

// The particles' own checks: the first one not finite, and the first
// outside the domain (their ids; -1: none).
struct ParticleFindings {
  std::int64_t bad = -1, lost = -1;
  double lost_distance = 0.0;
};

namespace {

// Those of [begin, end).
ParticleFindings FindBadParticles(const Particles& p, const GuardConfig& g, std::size_t begin,
                                  std::size_t end) {
  ParticleFindings f;
  for (std::size_t i = begin; i < end && f.bad < 0; ++i) {
    if (!IsFinite(p.position[i]) || !IsFinite(p.velocity[i]) || !IsFinite(p.angular_velocity[i]) ||
        !IsFinite(p.force[i])) {
      f.bad = p.id[i];
    }
  }
  for (std::size_t i = begin; g.domain_check && i < end && f.lost < 0; ++i) {
    if (Outside(p.position[i], g.domain_min, g.domain_max)) {
      f.lost = p.id[i];
      f.lost_distance = Norm(p.position[i]);
    }
  }
  return f;
}

}  // namespace

std::optional<GuardTrip> Simulation::CheckGuards() {
  if (domain_) return CheckGuardsSplit();
  return GuardTripOf(FindBadParticles(particles_, config_.guards, 0, particles_.size()),
                     [&] { return MeasureEnergies(*this).total(); },
                     [&] { return MeasureEnergies(*this).kinetic(); });
}

std::optional<GuardTrip> Simulation::GuardTripOf(const ParticleFindings& found,
                                                 const std::function<double()>& total_energy,
                                                 const std::function<double()>& kinetic_energy) {
  const GuardConfig& g = config_.guards;
  if (found.bad >= 0) {
    return Trip(*this, "non_finite", NAN, 0.0, found.bad, "a non-finite position, velocity or force");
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
  if (found.lost >= 0) {
    return Trip(*this, "particle_lost", found.lost_distance, 0.0, found.lost,
                "distance from the origin of a particle outside the domain");
  }
  if (!driven() && g.energy_growth_fraction > 0.0 && energy_scale_ > 0.0) {
    const double growth = total_energy() - energy_reference_;
    const double limit = g.energy_growth_fraction * energy_scale_;
    if (growth > limit) {
      return Trip(*this, "energy_growth", growth, limit, -1,
                  "growth of the total energy of an undriven scene (J)");
    }
  }
  if (g.kinetic_energy_limit > 0.0) {
    const double ke = kinetic_energy();
    if (ke > g.kinetic_energy_limit) {
      return Trip(*this, "kinetic_energy", ke, g.kinetic_energy_limit, -1, "kinetic energy (J)");
    }
  }
  return std::nullopt;
}

namespace {

// Energies summed rank after rank in one rank's order: each rank's `add`
// adds its share to the partial sum the rank before passed on.
template <typename Add>
Energies PassEnergiesAlong(DomainState& d, Add&& add) {
  ByteWriter zero;
  zero.Put(Energies{});
  const std::string sum = d.PassAlong(zero.bytes(), [&](const std::string& bytes) {
    ByteReader in(bytes);
    Energies e = in.Get<Energies>();
    add(e);
    ByteWriter next;
    next.Put(e);
    return next.Take();
  });
  ByteReader in(sum);
  return in.Get<Energies>();
}

}  // namespace

std::optional<GuardTrip> Simulation::CheckGuardsSplit() {
  DomainState& d = *domain_;
  const Particles& p = particles_;
  // The first rank's findings are the first in one rank's order.
  ByteWriter out;
  out.Put(FindBadParticles(p, config_.guards, d.owned_begin, d.owned_end));
  ParticleFindings first;
  for (const std::string& part : d.comm.AllGather(out.bytes())) {
    ByteReader in(part);
    const ParticleFindings theirs = in.Get<ParticleFindings>();
    if (first.bad < 0) first.bad = theirs.bad;
    if (first.lost < 0) {
      first.lost = theirs.lost;
      first.lost_distance = theirs.lost_distance;
    }
  }
  // The kinetic energy summed in one rank's order (MeasureEnergies').
  auto kinetic = [&] {
    return PassEnergiesAlong(d, [&](Energies& e) {
      AddParticleEnergies(*this, d.owned_begin, d.owned_end, e);
    }).kinetic();
  };
  return GuardTripOf(first, [&] { return WholeEnergies().total(); }, kinetic);
}

Energies Simulation::WholeEnergies() const {
  if (!domain_) return MeasureEnergies(*this);
  DomainState& d = *domain_;
  // The particles and the pairs in their rows rank after rank, then each
  // wall's contacts rank after rank: MeasureEnergies' order.
  Energies e = PassEnergiesAlong(d, [&](Energies& sum) {
    AddParticleAndPairEnergies(*this, d.owned_begin, d.owned_end, sum);
  });
  ByteWriter mine;
  for (const std::vector<double>& wall : WallContactEnergies(*this, d.owned_begin, d.owned_end)) {
    mine.PutVector(wall);
  }
  const std::vector<std::string> parts = d.comm.AllGather(mine.bytes());
  std::vector<ByteReader> ranks(parts.begin(), parts.end());
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    for (ByteReader& rank : ranks) {
      for (const double term : rank.GetVector<double>()) e.elastic += term;
    }
  }
  return e;
}

}  // namespace gyrocomp::core
