#include "gyrocomp/core/walls.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gyrocomp::core {

namespace {
double Azimuth(const Gyration& g, double time) {
  return g.start_azimuth + 2.0 * std::numbers::pi * g.speed * (time - g.start_time);
}
bool Tilting(const Gyration& g, double time) {
  return g.tilt_rate > 0.0 && time > g.tilt_start_time &&
         g.tilt_rate * (time - g.tilt_start_time) < g.tilt;
}
}  // namespace

double GyrationTilt(const Gyration& g, double time) {
  if (g.tilt_rate <= 0.0) return g.tilt;
  const double ramp = g.tilt_rate * std::max(0.0, time - g.tilt_start_time);
  return std::min(g.tilt, ramp);
}

Vec3 GyrationAxis(const Gyration& g, double time) {
  // a = Rz(psi) Rx(theta) Rz(-psi) z = Rz(psi) Rx(theta) z.
  const double psi = Azimuth(g, time);
  const double theta = GyrationTilt(g, time);
  const double s = std::sin(theta);
  return {s * std::sin(psi), -s * std::cos(psi), std::cos(theta)};
}

Vec3 GyrationAngularVelocity(const Gyration& g, double time) {
  // Q' Q^T = psi' [z - a]x + theta' [Rz(psi) x]x.
  const double psi_dot = 2.0 * std::numbers::pi * g.speed;
  Vec3 w = (Vec3{0.0, 0.0, 1.0} - GyrationAxis(g, time)) * psi_dot;
  if (Tilting(g, time)) {
    const double psi = Azimuth(g, time);
    w += Vec3{std::cos(psi), std::sin(psi), 0.0} * g.tilt_rate;
  }
  return w;
}

Wall MakePlane(const Vec3& point, const Vec3& normal, int material, double friction) {
  Wall w;
  w.kind = WallKind::kPlane;
  w.point = point;
  w.normal = Normalized(normal);
  w.material = material;
  w.friction = friction;
  return w;
}

Wall MakeCylinder(const Vec3& center, const Vec3& axis, double radius, int material,
                  double friction) {
  Wall w;
  w.kind = WallKind::kCylinder;
  w.center = center;
  w.axis = Normalized(axis);
  w.initial_axis = w.axis;
  w.radius = radius;
  w.material = material;
  w.friction = friction;
  return w;
}

void UpdateCylinderMotion(Wall& wall, double time) {
  if (wall.kind != WallKind::kCylinder) return;
  if (wall.gyration) {
    wall.axis = GyrationAxis(*wall.gyration, time);
    wall.angular_velocity = GyrationAngularVelocity(*wall.gyration, time);
  } else if (wall.rotation) {
    const Vec3& w = wall.rotation->angular_velocity;
    const double rate = Norm(w);
    wall.angular_velocity = w;
    // Closed form, so the axis does not drift over millions of steps.
    wall.axis = rate > 0.0 ? Rotate(wall.initial_axis, w / rate, rate * time) : wall.initial_axis;
  }
}



double ServoTarget(const ServoControl& s, double time) {
  if (s.ramp_time <= 0.0 || time >= s.ramp_start + s.ramp_time) return s.target_pressure;
  return s.target_pressure * std::max(0.0, time - s.ramp_start) / s.ramp_time;
}

double ServoPressure(const Wall& wall) {
  if (!wall.servo || wall.servo->area <= 0.0) return 0.0;
  return wall.normal_load / wall.servo->area;
}

ServoState ServoLaw(const ServoControl& s, const ServoState& now, double normal_load,
                    double contact_stiffness, double time, double half) {
  const double damping = 2.0 * s.damping_ratio * std::sqrt(s.mass * contact_stiffness);
  const double target = ServoTarget(s, time) * s.area;
  const double error = target - normal_load;
  const double force = error - damping * now.speed + now.integral;
  ServoState next;
  next.speed = now.speed + half * force / s.mass;
  next.integral = now.integral;
  // Without a damper there is no bias to take back; during the ramp the
  // target moves anyway. Clamped to the target so that nothing winds it
  // up, and at most a tenth of the error a half step where a very large
  // damping ratio would make tau_i shorter than the step.
  if (damping > 0.0 && time >= s.ramp_start + s.ramp_time) {
    const double gain = std::min(0.1, half * damping / (kServoIntegralTime * s.mass));
    next.integral = std::clamp(now.integral + gain * error, -std::abs(target), std::abs(target));
  }
  return next;
}

void ServoHalfKick(Wall& w, double time, double half) {
  if (!w.servo) return;
  const ServoState next = ServoLaw(*w.servo, {Dot(w.velocity, w.normal), w.servo_integral},
                                   w.normal_load, w.contact_stiffness, time, half);
  w.velocity = w.normal * next.speed;
  w.servo_integral = next.integral;
}

}  // namespace gyrocomp::core
