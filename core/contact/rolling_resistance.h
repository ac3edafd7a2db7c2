// Rolling resistance as an elastic-plastic spring: the model that LIGGGHTS
// users know as EPSD2 (Ai, Chen, Rotter & Ooi, Powder Technology 206, 2011,
// their type C without its dashpot). DEM users take it to stand in for the
// interlocking of angular grains that spheres lack (docs/physics.md,
// section 2b). The spring's torque on i, M_r, is the history:
//   - it is kept in the current tangent plane at its length as the contact
//     turns (as the tangential spring is);
//   - it grows by -k_r dtheta_r, the relative rotation of the step, w_i - w_j
//     times dt, less its twist about the normal;
//   - it is capped at mu_r R* |F_n|, where it stays while the rolling goes on
//     (the plastic part);
// with k_r = 2.25 mu_r^2 R*^2 k_n and k_n the Hertz spring's tangent
// stiffness 2 E* sqrt(R* delta). The torque acts on i, its opposite on j;
// it adds no force.
#pragma once

#include <cstddef>
#include <vector>

#include "contact/contact_model.h"

namespace gyrocomp::core {

// k_r = 2.25 mu_r^2 R*^2 k_n, N m / rad.
double RollingStiffness(double coefficient, double effective_radius, double normal_stiffness);

// The torque on i; advances `torque` (the spring's, the history) by the step.
Vec3 RollingResistanceTorque(const ModelContact& c, double coefficient, Vec3& torque);

class RollingResistanceModel final : public ContactModel {
 public:
  // mu_r of each material pair and of each wall against each material, mixed
  // as the friction coefficients are (material.h).
  RollingResistanceModel(const std::vector<Material>& materials, const std::vector<Wall>& walls);
  std::string_view name() const override { return "rolling_resistance"; }
  std::size_t history_size() const override { return 1; }
  ModelLoad PairLoad(const ModelContact& c, int mi, int mj, Vec3* history) const override;
  ModelLoad WallLoad(const ModelContact& c, int material, std::size_t wall,
                     Vec3* history) const override;

  // True where some material has a rolling resistance coefficient.
  static bool WantedBy(const std::vector<Material>& materials);

 private:
  ModelLoad Load(const ModelContact& c, double coefficient, Vec3* history) const;

  std::size_t material_count_;
  std::vector<double> pair_coefficient_;  // [mi * material_count + mj]
  std::vector<double> wall_coefficient_;  // [wall * material_count + m]
};

}  // namespace gyrocomp::core
