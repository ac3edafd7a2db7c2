// Walls: a plane (optionally moving at a fixed velocity), a plane under
// stress control (the servo plate of docs/physics.md section 4) and a cylinder
// that particles stay inside, with an arbitrary axis that may rotate rigidly
// about the cylinder's centre or gyrate without spinning (the mold).
#pragma once

#include <cmath>
#include <optional>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

// Stress control along the plane's normal:
//   M s'' = sigma A - F_particles - c s' + I,   I' = (sigma A - F_particles) / tau_i,
// with c = 2 zeta sqrt(M k) and k the summed tangent stiffness of the
// plate's contacts, so the damping follows the packing's stiffness. The
// damper alone would hold the packing at sigma A - c s' while it creeps (14%
// low at 10 kPa in 1000 cP); the integral I of the load error, from the end
// of the ramp on, takes that bias back. tau_i = kServoIntegralTime M / c:
// the loop on a packing of stiffness k is stable for tau_i > M / c, and a
// longer tau_i lags a creep that slows down (1.3% high at 10 kPa in 1000 cP
// with 3 M / c, 2.2% with 5, 4.6% with 10).
struct ServoControl {
  double target_pressure = 0.0;  // sigma, Pa (pushes along +normal)
  double area = 0.0;             // A, m^2
  double mass = 0.0;             // M, kg
  double damping_ratio = 0.5;    // zeta
  // Optional linear ramp of the target from 0 at ramp_start over ramp_time,
  // so a loose packing is loaded without a shock.
  double ramp_start = 0.0;       // s
  double ramp_time = 0.0;        // s; 0: the full target at once
};

// The target pressure at time t, with the ramp.
double ServoTarget(const ServoControl& s, double time);

// tau_i of the servo's integral term, in units of M / c.
inline constexpr double kServoIntegralTime = 3.0;

// Rigid rotation at a constant angular velocity about the cylinder's centre:
// the axis turns unless the rotation is about the axis itself (a drum).
struct SteadyRotation {
  Vec3 angular_velocity;  // rad/s
};

// Gyration without spin (docs/physics.md section 4): orientation
// Q(t) = Rz(psi) Rx(theta) Rz(-psi), psi = psi0 + 2 pi n (t - t0), so the axis
// is a(t) = Q z and the angular velocity is psi' (z - a(t)).
// While tilting (tilt_rate > 0) theta ramps from 0 at tilt_start_time up to
// `tilt`, adding theta' Rz(psi) x to the angular velocity.
struct Gyration {
  double tilt = 0.0;          // theta, rad
  double speed = 0.0;         // n, rev/s
  double start_time = 0.0;    // t0, s
  double start_azimuth = 0.0; // psi0, rad
  double tilt_rate = 0.0;     // rad/s; 0: tilted from the start
  double tilt_start_time = 0.0;
};

// theta(t), with the ramp.
double GyrationTilt(const Gyration& g, double time);

Vec3 GyrationAxis(const Gyration& g, double time);
Vec3 GyrationAngularVelocity(const Gyration& g, double time);

enum class WallKind { kPlane, kCylinder };

struct Wall {
  WallKind kind = WallKind::kPlane;
  int material = 0;
  double friction = 0.2;  // the wall's Coulomb coefficient against particles
  // A rigid wall adds no compliance: E* and G* of a contact are the
  // particle's alone (EffectiveYoungsModulusOnRigid). Otherwise its material
  // enters them like a second sphere's. Restitution and friction mix with
  // the material's either way.
  bool rigid = false;

  // Plane: points p with (p - point) . normal >= 0 are inside; normal is unit.
  Vec3 point;
  Vec3 normal{0.0, 0.0, 1.0};
  Vec3 velocity;                      // translation (servo: along normal)
  std::optional<ServoControl> servo;  // stress-controlled plane
  double servo_integral = 0.0;        // I, the servo's integral term, N

  // Cylinder: particles inside radius about the line center + s axis.
  Vec3 center;
  Vec3 axis{0.0, 0.0, 1.0};
  Vec3 initial_axis{0.0, 0.0, 1.0};
  double radius = 0.0;
  Vec3 angular_velocity;
  std::optional<SteadyRotation> rotation;
  std::optional<Gyration> gyration;

  // Accumulated each force pass: force exerted on the wall by particles,
  // the normal load pushing against it, contact count and tangent stiffness.
  Vec3 load;
  double normal_load = 0.0;
  double contact_stiffness = 0.0;
  int contacts = 0;
};

Wall MakePlane(const Vec3& point, const Vec3& normal, int material, double friction);
Wall MakeCylinder(const Vec3& center, const Vec3& axis, double radius, int material,
                  double friction);

// Sets the cylinder's axis and angular velocity for the given time
// (no-op for planes and static cylinders).
void UpdateCylinderMotion(Wall& wall, double time);

// Geometry of a sphere against a wall.
struct WallContact {
  double overlap = 0.0;  // > 0 in contact
  double gap = 0.0;      // surface distance (negative in contact)
  Vec3 normal;           // unit, from the wall towards the sphere centre
  Vec3 point;            // contact point on the wall surface
  Vec3 wall_velocity;    // velocity of the wall material at that point
};



// Cheap test (no square root) whether a sphere is within `range` of touching
// the wall, so the force loop skips the full contact for the rest.
inline bool NearWall(const Wall& wall, const Vec3& centre, double radius, double range) {
  if (wall.kind == WallKind::kPlane) {
    return Dot(centre - wall.point, wall.normal) < radius + range;
  }
  const Vec3 rel = centre - wall.center;
  const double along = Dot(rel, wall.axis);
  const double rho2 = SquaredNorm(rel) - along * along;
  const double inner = wall.radius - radius - range;
  return inner <= 0.0 || rho2 > inner * inner;
}

// Velocity of the cylinder's material at point p: w x (p - c).
inline Vec3 CylinderSurfaceVelocity(const Wall& wall, const Vec3& p) {
  return Cross(wall.angular_velocity, p - wall.center);
}

// Inline: evaluated for every particle and wall each step.
inline WallContact SphereWallContact(const Wall& wall, const Vec3& centre, double radius) {
  WallContact c;
  if (wall.kind == WallKind::kPlane) {
    const double d = Dot(centre - wall.point, wall.normal);
    c.gap = d - radius;
    c.overlap = -c.gap;
    c.normal = wall.normal;
    c.point = centre - wall.normal * d;
    c.wall_velocity = wall.velocity;
    return c;
  }
  const Vec3 rel = centre - wall.center;
  const double along = Dot(rel, wall.axis);
  const Vec3 perp = rel - wall.axis * along;
  const double rho = Norm(perp);
  c.gap = wall.radius - rho - radius;
  c.overlap = -c.gap;
  // On the axis every direction is as good; any unit vector normal to it.
  Vec3 outward = perp / rho;
  if (!(rho > 0.0)) {
    const Vec3 other = std::abs(wall.axis.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    outward = Normalized(Cross(wall.axis, other));
  }
  c.normal = -outward;
  c.point = wall.center + wall.axis * along + outward * wall.radius;
  c.wall_velocity = CylinderSurfaceVelocity(wall, c.point);
  return c;
}

// Pressure the particles exert on a servo plate: normal load / area.
double ServoPressure(const Wall& wall);

// The servo law as a pure function: the plate's speed along its normal and
// the integral term I after half a step of M s'' above at `time`, from the
// load the particles push the plate with and their summed contact stiffness.
struct ServoState {
  double speed = 0.0;     // s', m/s (along the plate's normal)
  double integral = 0.0;  // I, N
};
ServoState ServoLaw(const ServoControl& s, const ServoState& now, double normal_load,
                    double contact_stiffness, double time, double half_step);

// ServoLaw on a stress-controlled wall, from its normal load and contact
// stiffness summed over the last force pass. Nothing for a wall without a
// servo.
void ServoHalfKick(Wall& wall, double time, double half_step);

}  // namespace gyrocomp::core
