// The seam for contact models beyond the engine's own law (Hertz-Mindlin
// with Coulomb friction, and lubrication): a model sees each touching
// contact once a step, after the base law, with the base law's normal load,
// keeps its own history per contact and adds force and torque. Adding a
// model means a file in this folder, a line in MakeContactModels and its
// spec field; the engine's pass (core/engine/contact_model_pass.cc) is generic
// over them. Models run only where a material switches them on, so a run
// without any keeps the base law's speed and bits.
#pragma once

#include <cstddef>
#include <memory>
#include <string_view>
#include <vector>

#include "gyrocomp/core/material.h"
#include "gyrocomp/core/vec3.h"
#include "gyrocomp/core/walls.h"

namespace gyrocomp::core {

// One touching contact, particle i against particle j or a wall.
struct ModelContact {
  Vec3 normal;                    // unit, from j (or the wall) to i
  double overlap = 0.0;           // > 0
  double effective_radius = 0.0;  // R* (a wall: R_i)
  double normal_force = 0.0;      // |F_n| of the base law this step, >= 0
  double normal_stiffness = 0.0;  // dF_n/d(delta) of the Hertz spring, N/m
  // Mid-step angular velocities' difference w_i - w_j (a wall: w_i - its
  // own), rad/s, and the step, s.
  Vec3 relative_spin;
  double time_step = 0.0;
};

// What a model adds: a force on i (j gets its opposite) and a torque on each.
struct ModelLoad {
  Vec3 force;
  Vec3 torque_i, torque_j;
};

class ContactModel {
 public:
  virtual ~ContactModel() = default;
  virtual std::string_view name() const = 0;
  // Its history per contact, in Vec3s, as seen by i: zero when a contact
  // forms, cleared when it opens, negated when seen from j, and saved with
  // the engine's state.
  virtual std::size_t history_size() const = 0;
  // Particles of materials mi, mj; `history` has history_size() Vec3s.
  virtual ModelLoad PairLoad(const ModelContact& c, int mi, int mj, Vec3* history) const = 0;
  // Particle of material `material` against wall w.
  virtual ModelLoad WallLoad(const ModelContact& c, int material, std::size_t wall,
                             Vec3* history) const = 0;
};

// The models the materials switch on, in a fixed order (none: empty).
std::vector<std::unique_ptr<ContactModel>> MakeContactModels(const std::vector<Material>& materials,
                                                             const std::vector<Wall>& walls);

}  // namespace gyrocomp::core
