// The contact models' pass (contact/contact_model.h): after the base law's
// forces, on one thread, every touching pair in list order and then every
// wall's touching particles, so that the sums are the same for any thread
// count. The models get the base law's normal load (HertzMindlinNormal);
// their histories live beside the tangential ones (the neighbour list's
// extra arrays, the wall system's model histories).
#include <cmath>

#include "contact/contact_model.h"
#include "engine/force_pass.h"
#include "gyrocomp/core/simulation.h"

namespace gyrocomp::core {
namespace {

// Every model on one contact, their loads summed in the models' order. The
// contact's history channel c is history(c), gathered into `scratch` for
// the models (the first model's channels first) and written back.
template <class History, class Load>
ModelLoad RunModels(const std::vector<std::unique_ptr<ContactModel>>& models,
                    std::vector<Vec3>& scratch, History&& history, Load&& load) {
  ModelLoad total;
  std::size_t channel = 0;
  for (const auto& model : models) {
    const std::size_t size = model->history_size();
    for (std::size_t h = 0; h < size; ++h) scratch[h] = history(channel + h);
    const ModelLoad one = load(*model, scratch.data());
    for (std::size_t h = 0; h < size; ++h) history(channel + h) = scratch[h];
    total.force += one.force;
    total.torque_i += one.torque_i;
    total.torque_j += one.torque_j;
    channel += size;
  }
  return total;
}

}  // namespace

void Simulation::ApplyContactModels() {
  if (contact_models_.empty()) return;
  ApplyContactModelsToPairs();
  ApplyContactModelsToWalls();
}

bool Simulation::ApplyContactModelsToPair(std::size_t i, std::uint32_t k,
                                          std::vector<Vec3>& scratch) {
  Particles& p = particles_;
  const std::size_t j = neighbors_.partners()[k];
  const Vec3 d = p.position[i] - p.position[j];
  const double rsum = p.radius[i] + p.radius[j];
  const double dist2 = SquaredNorm(d);
  if (dist2 >= rsum * rsum) return false;
  const std::vector<Vec3>& vd = predict_velocities_ ? pass_->predicted_velocity : p.velocity;
  const std::vector<Vec3>& wd =
      predict_velocities_ ? pass_->predicted_angular_velocity : p.angular_velocity;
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
  const HertzNormal base = HertzMindlinNormal(s, PairParams(p.material[i], p.material[j]));
  ModelContact c;
  c.normal = normal;
  c.overlap = overlap;
  c.effective_radius = s.effective_radius;
  c.normal_force = base.force;
  c.normal_stiffness = base.stiffness;
  c.relative_spin = p.angular_velocity[i] - p.angular_velocity[j];
  c.time_step = config_.time_step;
  const ModelLoad total = RunModels(
      contact_models_, scratch,
      [&](std::size_t h) -> Vec3& { return neighbors_.extra_history(h)[k]; },
      [&](const ContactModel& model, Vec3* history) {
        return model.PairLoad(c, p.material[i], p.material[j], history);
      });
  p.force[i] += total.force;
  p.force[j] -= total.force;
  p.torque[i] += total.torque_i;
  p.torque[j] += total.torque_j;
  return true;
}

void Simulation::ApplyContactModelsToPairs() {
  const std::vector<std::uint32_t>& offsets = neighbors_.offsets();
  std::vector<Vec3> scratch(model_history_size_);
  auto clear = [&](std::uint32_t k) {
    for (std::size_t h = 0; h < model_history_size_; ++h) neighbors_.extra_history(h)[k] = {};
  };
  // The vector pass lists each block's touching pairs, ascending (its open
  // histories); the blocks' lists in order are the whole list's.
  bool listed = vector_kernel_ && !pass_->sinks.empty();
  for (std::size_t b = 0; listed && b < pass_->sinks.size(); ++b) {
    listed = pass_->open_histories[b].epoch == list_epoch_;
  }
  std::vector<std::uint32_t> now;
  now.reserve(pass_->model_contacts.size());
  if (listed) {
    std::size_t i = 0;
    for (std::size_t b = 0; b < pass_->sinks.size(); ++b) {
      for (const std::uint32_t k : pass_->open_histories[b].entries) {
        while (offsets[i + 1] <= k) ++i;
        if (ApplyContactModelsToPair(i, k, scratch)) now.push_back(k);
      }
    }
  } else {
    // Every entry once (the scalar pass lists none); a row's sure pairs
    // (neighbor_list.h) stay apart until the next build.
    const std::vector<std::uint32_t>& sure_begin = neighbors_.sure_begin();
    for (std::size_t i = 0; i + 1 < offsets.size(); ++i) {
      const std::uint32_t end = sure_begin.empty() ? offsets[i + 1] : sure_begin[i];
      for (std::uint32_t k = offsets[i]; k < end; ++k) {
        if (ApplyContactModelsToPair(i, k, scratch)) now.push_back(k);
      }
    }
  }
  // Clear the histories of the contacts that opened: those of the last pass
  // not touching now (both lists ascend), or, after a rebuild renumbered the
  // entries, every entry not touching now.
  std::size_t n = 0;
  auto touching = [&](std::uint32_t k) {
    while (n < now.size() && now[n] < k) ++n;
    return n < now.size() && now[n] == k;
  };
  if (pass_->model_contacts_epoch == list_epoch_) {
    for (const std::uint32_t k : pass_->model_contacts) {
      if (!touching(k)) clear(k);
    }
  } else {
    for (std::uint32_t k = 0; k < offsets.back(); ++k) {
      if (!touching(k)) clear(k);
    }
  }
  pass_->model_contacts.swap(now);
  pass_->model_contacts_epoch = list_epoch_;
}

void Simulation::ApplyContactModelsToWalls() {
  Particles& p = particles_;
  const double dt = config_.time_step;
  const std::vector<Vec3>& vd = predict_velocities_ ? pass_->predicted_velocity : p.velocity;
  const std::vector<Vec3>& wd =
      predict_velocities_ ? pass_->predicted_angular_velocity : p.angular_velocity;
  std::vector<Vec3> scratch(model_history_size_);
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
      const HertzNormal base = HertzMindlinNormal(s, params);
      c.normal_force = base.force;
      c.normal_stiffness = base.stiffness;
      c.relative_spin = p.angular_velocity[i] - wall.angular_velocity;
      c.time_step = dt;
      const ModelLoad total = RunModels(
          contact_models_, scratch, [&](std::size_t h) -> Vec3& { return history[h][i]; },
          [&](const ContactModel& model, Vec3* h) {
            return model.WallLoad(c, p.material[i], w, h);
          });
      p.force[i] += total.force;
      p.torque[i] += total.torque_i;
      wall.load -= total.force;
      wall.normal_load += Dot(total.force, wc.normal);
    }
  }
}

}  // namespace gyrocomp::core
