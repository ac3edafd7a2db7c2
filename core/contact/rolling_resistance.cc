#include "contact/rolling_resistance.h"

#include <cmath>

namespace gyrocomp::core {

double RollingStiffness(double coefficient, double effective_radius, double normal_stiffness) {
  return 2.25 * coefficient * coefficient * effective_radius * effective_radius * normal_stiffness;
}

Vec3 RollingResistanceTorque(const ModelContact& c, double coefficient, Vec3& torque) {
  const Vec3& n = c.normal;
  Vec3 m = torque;
  // Into the current tangent plane, at its length.
  const double m2 = SquaredNorm(m);
  if (m2 > 0.0) {
    const Vec3 projected = m - n * Dot(m, n);
    const double p2 = SquaredNorm(projected);
    m = p2 > 0.0 ? projected * std::sqrt(m2 / p2) : Vec3{};
  }
  // The step's rolling, without the twist about the normal.
  Vec3 turn = c.relative_spin * c.time_step;
  turn = turn - n * Dot(turn, n);
  m = m - turn * RollingStiffness(coefficient, c.effective_radius, c.normal_stiffness);
  const double limit = coefficient * c.effective_radius * c.normal_force;
  const double length2 = SquaredNorm(m);
  if (length2 > limit * limit) m = m * (limit / std::sqrt(length2));
  torque = m;
  return m;
}

bool RollingResistanceModel::WantedBy(const std::vector<Material>& materials) {
  for (const Material& m : materials) {
    if (m.rolling_friction > 0.0) return true;
  }
  return false;
}

RollingResistanceModel::RollingResistanceModel(const std::vector<Material>& materials,
                                               const std::vector<Wall>& walls)
    : material_count_(materials.size()) {
  const std::size_t nm = material_count_;
  pair_coefficient_.resize(nm * nm);
  for (std::size_t a = 0; a < nm; ++a) {
    for (std::size_t b = 0; b < nm; ++b) {
      pair_coefficient_[a * nm + b] = PairRollingFriction(materials[a], materials[b]);
    }
  }
  wall_coefficient_.resize(walls.size() * nm);
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Material& wall_material = materials.at(static_cast<std::size_t>(walls[w].material));
    for (std::size_t a = 0; a < nm; ++a) {
      wall_coefficient_[w * nm + a] = PairRollingFriction(materials[a], wall_material);
    }
  }
}

ModelLoad RollingResistanceModel::Load(const ModelContact& c, double coefficient,
                                       Vec3* history) const {
  if (coefficient <= 0.0) return {};
  const Vec3 m = RollingResistanceTorque(c, coefficient, history[0]);
  return {Vec3{}, m, -m};
}

ModelLoad RollingResistanceModel::PairLoad(const ModelContact& c, int mi, int mj,
                                           Vec3* history) const {
  const auto a = static_cast<std::size_t>(mi), b = static_cast<std::size_t>(mj);
  return Load(c, pair_coefficient_[a * material_count_ + b], history);
}

ModelLoad RollingResistanceModel::WallLoad(const ModelContact& c, int material, std::size_t wall,
                                           Vec3* history) const {
  return Load(c, wall_coefficient_[wall * material_count_ + static_cast<std::size_t>(material)],
              history);
}

}  // namespace gyrocomp::core
