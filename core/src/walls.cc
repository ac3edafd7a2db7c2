#include "gyrocomp/core/walls.h"

#include <cmath>
#include <numbers>

namespace gyrocomp::core {

Vec3 GyrationAxis(const Gyration& g, double time) {
  // a = Rz(psi) Rx(theta) Rz(-psi) z = Rz(psi) Rx(theta) z.
  const double psi = g.start_azimuth + 2.0 * std::numbers::pi * g.speed * (time - g.start_time);
  const double s = std::sin(g.tilt);
  return {s * std::sin(psi), -s * std::cos(psi), std::cos(g.tilt)};
}

Vec3 GyrationAngularVelocity(const Gyration& g, double time) {
  const double psi_dot = 2.0 * std::numbers::pi * g.speed;
  return (Vec3{0.0, 0.0, 1.0} - GyrationAxis(g, time)) * psi_dot;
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

Vec3 CylinderSurfaceVelocity(const Wall& wall, const Vec3& p) {
  return Cross(wall.angular_velocity, p - wall.center);
}

WallContact SphereWallContact(const Wall& wall, const Vec3& centre, double radius) {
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

double ServoPressure(const Wall& wall) {
  if (!wall.servo || wall.servo->area <= 0.0) return 0.0;
  return wall.normal_load / wall.servo->area;
}

}  // namespace gyrocomp::core
