// Head-on and oblique impacts run through the real engine, measured the way
// an experiment would: contact duration from the overlap crossings, peak
// overlap, and the velocities after separation.
#pragma once

#include <cmath>
#include <numbers>

#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core::testing {

struct ImpactSetup {
  Material material;
  double radius = 1e-3;
  Vec3 velocity{0.0, 0.0, -1.0};  // of the moving sphere (the other one, if any, mirrors it)
  Vec3 angular_velocity;
  bool against_wall = false;      // sphere on a plane z = 0, else two spheres
  bool rigid_wall = false;        // the plane adds no compliance (Wall::rigid)
  double steps_per_contact = 2000.0;
  double dt = 0.0;                // overrides steps_per_contact when > 0
  double onset_phase = 0.0;       // where in a step the contact begins, in [0, 1)
};

struct ImpactResult {
  double duration = 0.0;
  double peak_overlap = 0.0;
  Vec3 velocity_after;          // of the sphere that moved down
  Vec3 angular_velocity_after;
  double kinetic_before = 0.0;  // of the whole system
  double kinetic_after = 0.0;
  double effective_mass = 0.0;
  double effective_radius = 0.0;
  double effective_youngs = 0.0;
  double max_tangential_ratio = 0.0;  // max |F_t| / (mu F_n) seen
};

// Undamped Hertz theory, written out independently of the engine's helpers.
inline double TheoryPeakOverlap(double e_star, double r_star, double m_star, double v) {
  return std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
}
inline double TheoryContactDuration(double e_star, double r_star, double m_star, double v) {
  // 2 (delta_max / v) (2/5) B(2/5, 1/2)
  const double beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  return 2.0 * 0.4 * beta * TheoryPeakOverlap(e_star, r_star, m_star, v) / v;
}

inline double KineticEnergy(const Particles& p) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += 0.5 * p.Mass(i) * SquaredNorm(p.velocity[i]) +
         0.5 / p.inv_inertia[i] * SquaredNorm(p.angular_velocity[i]);
  }
  return e;
}

inline ImpactResult RunImpact(const ImpactSetup& s) {
  ImpactResult r;
  const Material& m = s.material;
  const double mass = m.density * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3);
  // A rigid flat: E* = E / (1 - nu^2), written out here, not the engine's helper.
  r.effective_youngs = s.against_wall && s.rigid_wall
                           ? m.youngs_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio)
                           : EffectiveYoungsModulus(m, m);
  r.effective_radius = s.against_wall ? s.radius : 0.5 * s.radius;
  r.effective_mass = s.against_wall ? mass : 0.5 * mass;
  const double vn = std::abs(s.velocity.z) * (s.against_wall ? 1.0 : 2.0);
  const double tc = TheoryContactDuration(r.effective_youngs, r.effective_radius,
                                          r.effective_mass, vn);
  EngineConfig config;
  config.time_step = s.dt > 0.0 ? s.dt : tc / s.steps_per_contact;
  config.guards.max_overlap_ratio = 1.0;
  Simulation sim({m}, config);
  // Start a few steps apart so the first step sees no contact.
  const double gap = (5.0 + s.onset_phase) * vn * config.time_step;
  if (s.against_wall) {
    sim.AddParticle(0, s.radius, 0, {0, 0, s.radius + gap}, s.velocity, s.angular_velocity);
    Wall plane = MakePlane({0, 0, 0}, {0, 0, 1}, 0, m.friction);
    plane.rigid = s.rigid_wall;
    sim.AddWall(plane);
  } else {
    sim.AddParticle(0, s.radius, 0, {0, 0, s.radius + 0.5 * gap}, s.velocity, s.angular_velocity);
    sim.AddParticle(1, s.radius, 0, {0, 0, -s.radius - 0.5 * gap}, -s.velocity,
                    -s.angular_velocity);
  }
  sim.Initialize();
  r.kinetic_before = KineticEnergy(sim.particles());

  auto overlap = [&]() {
    const Particles& p = sim.particles();
    if (s.against_wall) return s.radius - p.position[0].z;
    return 2.0 * s.radius - Norm(p.position[0] - p.position[1]);
  };
  double previous = overlap();
  double t_in = -1.0, t_out = -1.0;
  const double dt = config.time_step;
  for (long step = 0; step < static_cast<long>(50.0 * tc / dt) + 100; ++step) {
    sim.Step();
    const double now = overlap();
    if (t_in < 0.0 && now > 0.0) t_in = sim.time() - dt * now / (now - previous);
    if (t_in >= 0.0 && now > r.peak_overlap) r.peak_overlap = now;
    if (t_in >= 0.0 && now > 0.0 && m.friction > 0.0) {
      // The contact force is the total force on the sphere (no gravity here).
      const auto i = *sim.IndexOf(0);
      const Vec3 f = sim.particles().force[i];
      const Vec3 n = s.against_wall
                         ? Vec3{0, 0, 1}
                         : Normalized(sim.particles().position[i] -
                                      sim.particles().position[*sim.IndexOf(1)]);
      const double fn = Dot(f, n);
      const double ft = Norm(f - n * fn);
      if (fn > 0.0) r.max_tangential_ratio = std::max(r.max_tangential_ratio, ft / (m.friction * fn));
    }
    if (t_in >= 0.0 && previous > 0.0 && now <= 0.0) {
      t_out = sim.time() - dt * (-now) / (previous - now);
      break;
    }
    previous = now;
  }
  // Let it fly clear for a few steps (no force acts once separated).
  for (int k = 0; k < 3; ++k) sim.Step();
  r.duration = t_out - t_in;
  const auto i = *sim.IndexOf(0);
  r.velocity_after = sim.particles().velocity[i];
  r.angular_velocity_after = sim.particles().angular_velocity[i];
  r.kinetic_after = KineticEnergy(sim.particles());
  return r;
}

inline Material Glass() { return {"glass", 63e9, 0.23, 2500.0, 0.0, 1.0}; }
inline Material Steel() { return {"steel", 210e9, 0.30, 7800.0, 0.0, 1.0}; }
inline Material Letter() { return {"letter", 30e9, 0.20, 2650.0, 0.0, 1.0}; }
inline Material Rubber() { return {"rubber", 10e6, 0.45, 1100.0, 0.0, 1.0}; }

}  // namespace gyrocomp::core::testing
