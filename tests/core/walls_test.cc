// Wall geometry and kinematics: plane and cylinder contacts, the gyrating
// mold's axis and angular velocity against a numerically differentiated
// Q(t) = Rz(psi) Rx(theta) Rz(-psi), and the mold's surface velocity.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "gyrocomp/core/simulation.h"
#include "gyrocomp/core/walls.h"

namespace gyrocomp::core {
namespace {

using Matrix = std::array<std::array<double, 3>, 3>;

Matrix Multiply(const Matrix& a, const Matrix& b) {
  Matrix c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}
Vec3 Apply(const Matrix& m, const Vec3& v) {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
          m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}
Matrix Rz(double a) {
  return {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}};
}
Matrix Rx(double a) {
  return {{{1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)}}};
}
Matrix Orientation(const Gyration& g, double t) {
  const double psi = g.start_azimuth + 2 * std::numbers::pi * g.speed * (t - g.start_time);
  return Multiply(Multiply(Rz(psi), Rx(g.tilt)), Rz(-psi));
}

TEST(Gyration, AxisIsQTimesZ) {
  const Gyration g{0.25 * std::numbers::pi / 180.0, 0.5, 0.1, 0.3};
  for (double t : {0.0, 0.1, 0.37, 1.9}) {
    const Vec3 expected = Apply(Orientation(g, t), {0, 0, 1});
    EXPECT_NEAR(Norm(GyrationAxis(g, t) - expected), 0.0, 1e-14);
    EXPECT_NEAR(std::acos(GyrationAxis(g, t).z), g.tilt, 1e-12);
  }
}

TEST(Gyration, WallVelocityIsOmegaCrossRelativePosition) {
  // A material point of the mold follows p(t) = c + Q(t) Q(t0)^T (p0 - c);
  // its central-difference velocity must equal w_m x (p - c).
  const Gyration g{1.25 * std::numbers::pi / 180.0, 30.0 / 60.0, 0.0, 0.0};
  Wall mold = MakeCylinder({0.01, -0.02, 0.03}, {0, 0, 1}, 0.02, 0, 0.2);
  mold.gyration = g;
  const Vec3 c = mold.center;
  for (double t0 : {0.05, 0.4, 1.3}) {
    UpdateCylinderMotion(mold, t0);
    const Matrix q0 = Orientation(g, t0);
    Matrix q0t{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) q0t[i][j] = q0[j][i];
    for (const Vec3& p0 : {Vec3{0.03, -0.02, 0.05}, Vec3{-0.01, 0.0, 0.0}, Vec3{0.01, 0.0, 0.03}}) {
      const double h = 1e-6;
      auto at = [&](double t) { return c + Apply(Multiply(Orientation(g, t), q0t), p0 - c); };
      const Vec3 numeric = (at(t0 + h) - at(t0 - h)) / (2 * h);
      const Vec3 analytic = CylinderSurfaceVelocity(mold, p0);
      EXPECT_NEAR(Norm(numeric - analytic), 0.0, 1e-8 * (Norm(analytic) + 1e-12));
      EXPECT_GT(Norm(analytic), 0.0);
    }
  }
}

TEST(Gyration, TiltRampVelocityMatchesTheNumericalDerivative) {
  // While theta ramps (here together with psi) the axis moves with w x a.
  Gyration g{0.3, 0.5, 0.0, 0.4, 2.0, 0.1};
  for (double t : {0.12, 0.2, 0.24}) {
    const double h = 1e-7;
    const Vec3 numeric = (GyrationAxis(g, t + h) - GyrationAxis(g, t - h)) / (2 * h);
    const Vec3 analytic = Cross(GyrationAngularVelocity(g, t), GyrationAxis(g, t));
    EXPECT_NEAR(Norm(numeric - analytic), 0.0, 1e-7 * Norm(analytic)) << t;
  }
  EXPECT_NEAR(GyrationTilt(g, 0.05), 0.0, 1e-15);
  EXPECT_NEAR(GyrationTilt(g, 0.2), 0.2, 1e-15);
  EXPECT_NEAR(GyrationTilt(g, 5.0), 0.3, 1e-15);
}

TEST(Gyration, TheMoldWobblesWithoutSpinning) {
  // Q(t) is at every instant a rotation by exactly theta about a horizontal
  // axis (trace 1 + 2 cos theta): material points wobble, never go round.
  const Gyration g{0.02, 2.0, 0.0, 0.0};
  for (double t = 0.0; t < 2.0; t += 0.0371) {
    const Matrix q = Orientation(g, t);
    EXPECT_NEAR(q[0][0] + q[1][1] + q[2][2], 1.0 + 2.0 * std::cos(g.tilt), 1e-14);
    Wall mold = MakeCylinder({0, 0, 0}, {0, 0, 1}, 0.02, 0, 0.2);
    mold.gyration = g;
    UpdateCylinderMotion(mold, t);
    EXPECT_NEAR(mold.angular_velocity.z, 2 * std::numbers::pi * g.speed * (1 - std::cos(g.tilt)),
                1e-12);
  }
}

TEST(SteadyRotation, DrumSurfaceMovesTangentially) {
  Wall drum = MakeCylinder({0, 0, 0}, {0, 0, 1}, 0.05, 0, 0.2);
  drum.rotation = SteadyRotation{{0, 0, 2.0}};
  UpdateCylinderMotion(drum, 0.7);
  EXPECT_NEAR(Norm(drum.axis - Vec3{0, 0, 1}), 0.0, 1e-15);
  const WallContact wc = SphereWallContact(drum, {0.049, 0, 0.01}, 0.002);
  EXPECT_NEAR(wc.overlap, 0.001, 1e-15);
  EXPECT_NEAR(Norm(wc.normal - Vec3{-1, 0, 0}), 0.0, 1e-15);
  EXPECT_NEAR(Norm(wc.wall_velocity - Vec3{0, 0.1, 0}), 0.0, 1e-15);  // w R along +y
}

TEST(SteadyRotation, TiltedRotationTurnsTheAxisInClosedForm) {
  Wall w = MakeCylinder({0, 0, 0}, {0, 0, 1}, 0.05, 0, 0.2);
  w.rotation = SteadyRotation{{std::numbers::pi, 0, 0}};  // half a turn per second about x
  UpdateCylinderMotion(w, 0.5);
  EXPECT_NEAR(Norm(w.axis - Vec3{0, -1, 0}), 0.0, 1e-12);
}

TEST(PlaneContact, OverlapNormalAndPoint) {
  const Wall plane = MakePlane({0, 0, 0.1}, {0, 0, 2}, 0, 0.2);
  const WallContact wc = SphereWallContact(plane, {0.3, 0.2, 0.1009}, 0.001);
  EXPECT_NEAR(wc.overlap, 1e-4, 1e-15);
  EXPECT_NEAR(Norm(wc.point - Vec3{0.3, 0.2, 0.1}), 0.0, 1e-15);
  EXPECT_NEAR(Norm(wc.normal - Vec3{0, 0, 1}), 0.0, 1e-15);
}

TEST(TiltedMold, ContactUsesThePerpendicularDistanceToTheTiltedAxis) {
  Wall mold = MakeCylinder({0, 0, 0}, {0, 0, 1}, 0.02, 0, 0.2);
  mold.gyration = Gyration{0.1, 1.0, 0.0, 0.0};
  UpdateCylinderMotion(mold, 0.0);  // psi = 0: axis (0, -sin 0.1, cos 0.1)
  const Vec3 a = mold.axis;
  const Vec3 side = Normalized(Cross(a, {1, 0, 0}));
  const Vec3 p = a * 0.01 + side * 0.0195;  // 0.5 mm from the wall
  const WallContact wc = SphereWallContact(mold, p, 0.001);
  EXPECT_NEAR(wc.overlap, 0.0005, 1e-12);
  EXPECT_NEAR(Norm(wc.normal + side), 0.0, 1e-12);
  EXPECT_NEAR(Norm(wc.wall_velocity - Cross(mold.angular_velocity, wc.point)), 0.0, 1e-15);
}

TEST(MovingPlane, SphereFeelsTheWallVelocity) {
  // A frictionless sphere at rest hit by an elastic plane moving at u leaves
  // at 2u (the plane is infinitely heavy).
  Material m{"m", 1e8, 0.3, 1000.0, 0.0, 1.0};
  EngineConfig config;
  config.time_step = 2e-7;
  Simulation sim({m}, config);
  sim.AddParticle(0, 1e-3, 0, {0, 0, 1.01e-3});
  Wall plane = MakePlane({0, 0, 0}, {0, 0, 1}, 0, 0.0);
  plane.velocity = {0, 0, 0.2};
  sim.AddWall(plane);
  sim.Initialize();
  sim.RunUntil(2e-3);
  EXPECT_NEAR(sim.particles().velocity[0].z, 0.4, 0.4 * 0.002);
}

}  // namespace
}  // namespace gyrocomp::core
