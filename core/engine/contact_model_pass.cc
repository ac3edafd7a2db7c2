// The contact models' pass (contact/contact_model.h): after the base law's
// forces, on one thread, every touching pair in list order and then every
// wall's touching particles, so that the sums are the same for any thread
// count. The models get the base law's normal load; their histories live
// beside the tangential one (the neighbour list's extra arrays, and per wall
// and particle here).
#include <cmath>

#include "contact/contact_model.h"
#include "gyrocomp/core/simulation.h"
#include "engine/force_pass.h"

namespace gyrocomp::core {

namespace {

// |F_n| of the base law for this contact: its normal force does not depend
// on the tangential history, so a copy of the history serves.
double BaseNormalForce(const ContactState& c, const HertzMindlinParams& params, Vec3 history) {
  return HertzMindlinForce(c, params, history).normal_magnitude;
}

}  // namespace

void Simulation::ApplyContactModels() {
  if (contact_models_.empty()) return;
  Particles& p = particles_;
  const double dt = config_.time_step;
  const std::vector<Vec3>& vd = predict_velocities_ ? pass_->predicted_velocity : p.velocity;
  const std::vector<Vec3>& wd = predict_velocities_ ? pass_->predicted_angular_velocity : p.angular_velocity;
  const std::vector<std::uint32_t>& offsets = neighbors_.offsets();
  const std::vector<std::uint32_t>& partners = neighbors_.partners();
  std::vector<Vec3> scratch(model_history_size_);

  // The models' histories of entry k gathered into `scratch`, and back.
  auto run_pair = [&](std::size_t k, const ModelContact& c, int mi, int mj) {
    ModelLoad total;
    std::size_t channel = 0;
    for (const auto& model : contact_models_) {
      const std::size_t size = model->history_size();
      for (std::size_t h = 0; h < size; ++h) scratch[h] = neighbors_.extra_history(channel + h)[k];
      const ModelLoad load = model->PairLoad(c, mi, mj, scratch.data());
      for (std::size_t h = 0; h < size; ++h) neighbors_.extra_history(channel + h)[k] = scratch[h];
      total.force += load.force;
      total.torque_i += load.torque_i;
      total.torque_j += load.torque_j;
      channel += size;
    }
    return total;
  };

  for (std::size_t i = 0; i + 1 < offsets.size(); ++i) {
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::size_t j = partners[k];
      const Vec3 d = p.position[i] - p.position[j];
      const double rsum = p.radius[i] + p.radius[j];
      const double dist2 = SquaredNorm(d);
      if (dist2 >= rsum * rsum) {
        for (std::size_t h = 0; h < model_history_size_; ++h) neighbors_.extra_history(h)[k] = {};
        continue;
      }
      const double dist = std::sqrt(dist2);
      const Vec3 normal = d * (1.0 / dist);
      const double overlap = rsum - dist;
      const double ai = p.radius[i] - 0.5 * overlap, aj = p.radius[j] - 0.5 * overlap;
      ContactState s;
      s.normal = normal;
      s.overlap = overlap;
      s.relative_velocity = vd[i] - vd[j] - Cross(wd[i] * ai + wd[j] * aj, normal);
      s.effective_radius = p.radius[i] * p.radius[j] / rsum;
      s.effective_mass = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
      const HertzMindlinParams& params = PairParams(p.material[i], p.material[j]);
      ModelContact c;
      c.normal = normal;
      c.overlap = overlap;
      c.effective_radius = s.effective_radius;
      c.normal_force = BaseNormalForce(s, params, neighbors_.history()[k]);
      c.normal_stiffness =
          HertzTangentStiffness(params.effective_youngs, s.effective_radius, overlap);
      c.relative_spin = p.angular_velocity[i] - p.angular_velocity[j];
      c.time_step = dt;
      const ModelLoad load = run_pair(k, c, p.material[i], p.material[j]);
      p.force[i] += load.force;
      p.force[j] -= load.force;
      p.torque[i] += load.torque_i;
      p.torque[j] += load.torque_j;
    }
  }

  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_.walls()[w];
    std::vector<Vec3>* history = &walls_.model_history(w, 0);
    for (const std::uint32_t i : pass_->wall_candidates[w].particles) {
      const double ri = p.radius[i];
      const WallContact wc = SphereWallContact(wall, p.position[i], ri);
      if (wc.overlap <= 0.0) {
        for (std::size_t h = 0; h < model_history_size_; ++h) history[h][i] = {};
        continue;
      }
      const double ai = ri - wc.overlap;
      ContactState s;
      s.normal = wc.normal;
      s.overlap = wc.overlap;
      s.relative_velocity = vd[i] - Cross(wd[i] * ai, wc.normal) - wc.wall_velocity;
      s.effective_radius = ri;
      s.effective_mass = p.Mass(i);
      const HertzMindlinParams& params = WallParams(p.material[i], w);
      ModelContact c;
      c.normal = wc.normal;
      c.overlap = wc.overlap;
      c.effective_radius = ri;
      c.normal_force = BaseNormalForce(s, params, walls_.history(w)[i]);
      c.normal_stiffness = HertzTangentStiffness(params.effective_youngs, ri, wc.overlap);
      c.relative_spin = p.angular_velocity[i] - wall.angular_velocity;
      c.time_step = dt;
      ModelLoad total;
      std::size_t channel = 0;
      for (const auto& model : contact_models_) {
        const std::size_t size = model->history_size();
        for (std::size_t h = 0; h < size; ++h) scratch[h] = history[channel + h][i];
        const ModelLoad load = model->WallLoad(c, p.material[i], w, scratch.data());
        for (std::size_t h = 0; h < size; ++h) history[channel + h][i] = scratch[h];
        total.force += load.force;
        total.torque_i += load.torque_i;
        channel += size;
      }
      p.force[i] += total.force;
      p.torque[i] += total.torque_i;
      wall.load -= total.force;
      wall.normal_load += Dot(total.force, wc.normal);
    }
  }
}

}  // namespace gyrocomp::core
