// Oblique impacts of a sphere on a plane. Gross sliding must give the
// rigid-body impulse result. A sticking elastic impact conserves the angular
// momentum about the contact point exactly (the contact force acts there) and
// kinetic energy up to the small loss of the incremental Mindlin spring: its
// stiffness falls with the overlap while it is loaded, and as F_n -> 0 at
// separation the contact must slip a little (F_t / F_n grows like 1 / delta).
#include <gtest/gtest.h>

#include "gyrocomp/core/hertz_mindlin.h"
#include "impact_harness.h"

namespace gyrocomp::core::testing {
namespace {

TEST(CoulombLimit, KernelNeverExceedsFrictionAndShortensTheSpring) {
  HertzMindlinParams p{15e9, 6e9, 0.3, 0.25};
  ContactState c;
  c.normal = {0, 0, 1};
  c.overlap = 1e-6;
  c.effective_radius = 1e-3;
  c.effective_mass = 1e-5;
  c.relative_velocity = {2.0, 0.5, -0.1};
  c.slip = c.relative_velocity * 1e-7;
  Vec3 history{3e-6, 0, 0};
  const ContactForce f = HertzMindlinForce(c, p, history);
  EXPECT_TRUE(f.sliding);
  EXPECT_NEAR(Norm(f.tangential), p.friction * f.normal_magnitude, 1e-12 * f.normal_magnitude);
  // The spring alone gives mu |F_n| after the correction.
  const double st = 8.0 * p.effective_shear * std::sqrt(c.effective_radius * c.overlap);
  EXPECT_NEAR(st * Norm(history), p.friction * f.normal_magnitude, 1e-9 * f.normal_magnitude);
  EXPECT_NEAR(Dot(f.tangential, c.normal), 0.0, 1e-15);
}

TEST(CoulombLimit, HistoryIsReprojectedIntoTheTangentPlaneKeepingItsLength) {
  HertzMindlinParams p{15e9, 6e9, 0.0, 10.0};  // no damping, no sliding
  ContactState c;
  c.normal = Normalized({0, 0.1, 1});
  c.overlap = 1e-6;
  c.effective_radius = 1e-3;
  c.effective_mass = 1e-5;
  Vec3 history{1e-7, 0, 1e-8};  // tilted out of the new tangent plane
  const double length = Norm(history);
  HertzMindlinForce(c, p, history);
  EXPECT_NEAR(Norm(history), length, 1e-18);
  EXPECT_NEAR(Dot(history, c.normal), 0.0, 1e-20);
}

TEST(ObliqueImpact, GrossSlidingMatchesImpulseTheory) {
  for (double e : {0.5, 0.9}) {
    for (double mu : {0.1, 0.3}) {
      ImpactSetup s;
      s.material = Letter();
      s.material.restitution = e;
      s.material.friction = mu;
      s.against_wall = true;
      const double vn = 0.5, vt = 5.0;  // vt > (7/2) mu (1 + e) vn: slides throughout
      s.velocity = {vt, 0.0, -vn};
      s.steps_per_contact = 1000.0;
      const ImpactResult r = RunImpact(s);
      const double dvt = mu * (1.0 + e) * vn;
      EXPECT_NEAR(r.velocity_after.z / (e * vn), 1.0, 0.01) << "e " << e << " mu " << mu;
      EXPECT_NEAR((vt - r.velocity_after.x) / dvt, 1.0, 0.01) << "e " << e << " mu " << mu;
      // Spin from the friction impulse: I dw = R mu J_n, about +y for motion along +x.
      const double dw = 2.5 * dvt / s.radius;
      EXPECT_NEAR(r.angular_velocity_after.y / dw, 1.0, 0.01) << "e " << e << " mu " << mu;
      EXPECT_NEAR(r.max_tangential_ratio, 1.0, 1e-6);
    }
  }
}

TEST(ObliqueImpact, StickingElasticImpactConservesEnergyAndAngularMomentum) {
  for (double angle_deg : {5.0, 20.0, 45.0}) {
    ImpactSetup s;
    s.material = Letter();
    s.material.restitution = 1.0;  // no dampers at all
    s.material.friction = 50.0;    // never reaches the Coulomb limit
    s.against_wall = true;
    const double speed = 0.5;
    const double a = angle_deg * std::numbers::pi / 180.0;
    s.velocity = {speed * std::sin(a), 0.0, -speed * std::cos(a)};
    s.angular_velocity = {0.0, 20.0, 0.0};
    s.steps_per_contact = 2000.0;
    const ImpactResult r = RunImpact(s);
    EXPECT_NEAR(r.kinetic_after / r.kinetic_before, 1.0, 0.01) << angle_deg << " deg";
    // L_y about the contact point: I w_y + m R v_x (the contact force acts there).
    const double m = s.material.density * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3);
    const double inertia = 0.4 * m * s.radius * s.radius;
    const double before = inertia * s.angular_velocity.y + m * s.radius * s.velocity.x;
    const double after =
        inertia * r.angular_velocity_after.y + m * s.radius * r.velocity_after.x;
    EXPECT_NEAR(after / before, 1.0, 0.005) << angle_deg << " deg";
    // The normal rebound is elastic.
    EXPECT_NEAR(r.velocity_after.z / -s.velocity.z, 1.0, 0.001);
  }
}

}  // namespace
}  // namespace gyrocomp::core::testing
