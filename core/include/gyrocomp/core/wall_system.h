// The engine's walls as one system: the walls, each wall's contact constants
// against each material, and every particle's contact histories against
// every wall (the tangential spring's and the contact models'), kept in the
// particles' order; the walls' motion, the servo law's half kicks and the
// loads a force pass sums on them. Simulation owns one; a force pass reads
// it and writes the loads.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/hertz_mindlin.h"
#include "gyrocomp/core/material.h"
#include "gyrocomp/core/walls.h"

namespace gyrocomp::core {

// One wall's sums over its contacts in (part of) a force pass.
struct WallLoad {
  Vec3 load;
  double normal_load = 0.0;
  double contact_stiffness = 0.0;
  int contacts = 0;
};

class WallSystem {
 public:
  std::size_t Add(const Wall& wall);
  std::size_t size() const { return walls_.size(); }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }

  // The contact constants of each wall against each material (`damping`
  // gives the damping factor of a restitution), and histories for
  // `particles` particles with `model_history_size` Vec3s of the contact
  // models' each.
  void Initialize(const std::vector<Material>& materials, std::size_t particles,
                  std::size_t model_history_size, const std::function<double(double)>& damping);
  bool any_friction() const;
  bool any_damping() const;
  // Wall w's constants by particle material: [material].
  const HertzMindlinParams* params(std::size_t w) const { return params_[w].data(); }
  const HertzMindlinParams& Params(int material, std::size_t w) const {
    return params_[w][static_cast<std::size_t>(material)];
  }

  // Tangential history of each particle against wall w, and the contact
  // models' history h.
  std::vector<Vec3>& history(std::size_t w) { return history_[w]; }
  const std::vector<Vec3>& history(std::size_t w) const { return history_[w]; }
  std::vector<Vec3>& model_history(std::size_t w, std::size_t h) {
    return model_history_[w * model_history_size_ + h];
  }
  const std::vector<Vec3>& model_history(std::size_t w, std::size_t h) const {
    return model_history_[w * model_history_size_ + h];
  }
  // Every history of wall w as channels: 0 the tangential one, 1 + h the
  // contact models' h; and the channels per wall.
  std::size_t history_channels() const { return 1 + model_history_size_; }
  std::vector<Vec3>& channel(std::size_t w, std::size_t c) {
    return c == 0 ? history_[w] : model_history(w, c - 1);
  }
  const std::vector<Vec3>& channel(std::size_t w, std::size_t c) const {
    return c == 0 ? history_[w] : model_history(w, c - 1);
  }
  // The particles were reordered: new[i] = old[order[i]].
  void ApplyOrder(const std::vector<std::size_t>& order);

  // Each wall's load, normal load, stiffness and contacts: the sums of the
  // pass's parts, in order.
  void SumLoads(const std::vector<std::vector<WallLoad>>& parts);
  // True if a wall moves by itself or under stress control.
  bool driven() const;
  // The servo law's half kick of every stress-controlled wall at `time`.
  void ServoHalfKick(double time, double half_step);
  // Planes translate by their velocity over dt; cylinders take their motion at `time`.
  void Move(double time, double dt);
  // Cylinders' axes and angular velocities at `time`.
  void UpdateMotion(double time);

  // The walls and the histories, in a fixed order (Simulation's state).
  void SaveState(ByteWriter& out) const;
  // Throws std::runtime_error if the state has another wall or particle count.
  void RestoreState(ByteReader& in, std::size_t particles, bool with_servo_integral);

 private:
  std::vector<Wall> walls_;
  std::vector<std::vector<HertzMindlinParams>> params_;  // [wall][material]
  std::vector<std::vector<Vec3>> history_;               // [wall][particle]
  std::size_t model_history_size_ = 0;
  std::vector<std::vector<Vec3>> model_history_;  // [wall * size + h][particle]
};

}  // namespace gyrocomp::core
