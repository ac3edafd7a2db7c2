#include "gyrocomp/core/particles.h"

#include <numbers>

namespace gyrocomp::core {

std::size_t Particles::Add(std::int64_t particle_id, double r, double density, int mat,
                           const Vec3& x, const Vec3& v, const Vec3& w) {
  const double mass = density * (4.0 / 3.0) * std::numbers::pi * r * r * r;
  id.push_back(particle_id);
  material.push_back(mat);
  radius.push_back(r);
  inv_mass.push_back(1.0 / mass);
  inv_inertia.push_back(1.0 / (0.4 * mass * r * r));
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(w);
  force.emplace_back();
  torque.emplace_back();
  local_count_ = radius.size();
  return radius.size() - 1;
}

void Particles::Resize(std::size_t n) {
  id.resize(n);
  material.resize(n);
  radius.resize(n);
  inv_mass.resize(n);
  inv_inertia.resize(n);
  position.resize(n);
  velocity.resize(n);
  angular_velocity.resize(n);
  force.resize(n);
  torque.resize(n);
  local_count_ = n;
}

double Particles::Volume(std::size_t i) const {
  const double r = radius[i];
  return (4.0 / 3.0) * std::numbers::pi * r * r * r;
}

void Particles::Reorder(const std::vector<std::size_t>& order) {
  ApplyOrder(id, order);
  ApplyOrder(material, order);
  ApplyOrder(radius, order);
  ApplyOrder(inv_mass, order);
  ApplyOrder(inv_inertia, order);
  ApplyOrder(position, order);
  ApplyOrder(velocity, order);
  ApplyOrder(angular_velocity, order);
  ApplyOrder(force, order);
  ApplyOrder(torque, order);
}

}  // namespace gyrocomp::core
