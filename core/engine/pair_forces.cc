// The particle-particle force loop over the half neighbour list.
#include <algorithm>
#include <cmath>

#include "gyrocomp/core/simulation.h"
#include "engine/force_pass.h"
#include "kernels/pair_kernel.h"

#include "gyrocomp/core/lubrication_single.h"

namespace gyrocomp::core {

void Simulation::ComputePairForces(std::size_t row_begin, std::size_t row_end, ForceSink& sink) {
  if (vector_kernel_) {
    ComputePairForcesVectorized(row_begin, row_end, sink);
    return;
  }
  Particles& p = particles_;
  const double dt = config_.time_step;
  const double inv_dt = 1.0 / dt;
  const LubricationParams& lub = config_.lubrication;
  const bool fluid = lub.enabled();
  const double reach = fluid ? lub.cutoff_max : 0.0;
  const bool rotation = rotation_;
  const bool predict = predict_velocities_;
  // Raw pointers to distinct arrays: the compiler may then keep them in
  // registers instead of reloading them after every store to a force.
  const std::uint32_t* __restrict offsets = neighbors_.offsets().data();
  const std::uint32_t* __restrict partners = neighbors_.partners().data();
  Vec3* __restrict history = neighbors_.history().data();
  const Vec3* __restrict x = p.position.data();
  const Vec3* __restrict v = p.velocity.data();
  const Vec3* __restrict w = p.angular_velocity.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict inv_mass = p.inv_mass.data();
  const int* __restrict material = p.material.data();
  // Dampers see the velocities at the end of the step, springs the mid-step slip.
  const Vec3* __restrict vd = predict ? pass_->predicted_velocity.data() : v;
  const Vec3* __restrict wd = predict ? pass_->predicted_angular_velocity.data() : w;
  Vec3* __restrict force = sink.force;
  Vec3* __restrict torque = sink.torque;
  FluidLoad* __restrict fluid_load = fluid ? sink.fluid : nullptr;
  // Partners from spill_from on: a threaded pass's later blocks' rows.
  const std::size_t spill_from = sink.spill.from;
  Vec3* __restrict spill_force = sink.spill.force;
  Vec3* __restrict spill_torque = sink.spill.torque;
  FluidLoad* __restrict spill_fluid_load = sink.spill.fluid;
  const std::size_t material_count = materials_.size();
  const HertzMindlinParams* params = pair_params_.data();

  double max_overlap_ratio = sink.max_overlap_ratio;
  std::int64_t max_overlap_particle = sink.max_overlap_particle;
  std::int64_t sliding = 0;
  for (std::size_t i = row_begin; i < row_end; ++i) {
    const Vec3 xi = x[i];
    const double ri = radius[i];
    const HertzMindlinParams* params_i =
        params + static_cast<std::size_t>(material[i]) * material_count;
    Vec3 force_i;
    Vec3 torque_i;
    // The row's lubrication sums, four of them (pair_kernel.h says why).
    Vec3 fluid_force_i[4];
    Vec3 fluid_torque_i[4];
    int lane = 0;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::size_t j = partners[k];
      const Vec3 d = xi - x[j];
      const double rj = radius[j];
      const double rsum = ri + rj;
      const double range = rsum + reach;
      const double dist2 = SquaredNorm(d);
      if (dist2 >= range * range) {
        ClearTangentialHistory(history[k]);
        continue;
      }
      const double dist = std::sqrt(dist2);
      const Vec3 normal = d * (1.0 / dist);
      const double overlap = rsum - dist;
      const double r_star = ri * rj / rsum;

      if (overlap > 0.0) {
        const double ai = ri - 0.5 * overlap;
        const double aj = rj - 0.5 * overlap;
        ContactState c;
        c.normal = normal;
        c.overlap = overlap;
        c.slip = (v[i] - v[j] - Cross(w[i] * ai + w[j] * aj, normal)) * dt;
        c.relative_velocity =
            predict ? vd[i] - vd[j] - Cross(wd[i] * ai + wd[j] * aj, normal) : c.slip * inv_dt;
        c.effective_radius = r_star;
        c.effective_mass = 1.0 / (inv_mass[i] + inv_mass[j]);
        const ContactForce f = HertzMindlinForce(c, params_i[material[j]], history[k]);
        force_i += f.force;
        (j < spill_from ? force : spill_force)[j] -= f.force;
        if (rotation) {
          const Vec3 t = Cross(f.tangential, normal);
          torque_i += t * ai;
          (j < spill_from ? torque : spill_torque)[j] += t * aj;
        }
        sliding += f.sliding ? 1 : 0;
        // The ratio's division only when it can be a new maximum.
        const double r_min = std::min(ri, rj);
        if (overlap > max_overlap_ratio * r_min) {
          max_overlap_ratio = overlap / r_min;
          max_overlap_particle = p.id[ri <= rj ? i : j];
        }
      } else {
        ClearTangentialHistory(history[k]);
      }

      if (fluid && lub.single_precision) {
        const LubricationPairLoad f =
            LubricationPairForceSingle(d, ri, rj, vd[i] - vd[j], wd[i], wd[j], lub);
        FluidLoad& load_j = (j < spill_from ? fluid_load : spill_fluid_load)[j];
        fluid_force_i[lane] += f.force;
        load_j.force -= f.force;
        fluid_torque_i[lane] += f.torque_i;
        load_j.torque += f.torque_j;
        lane = (lane + 1) & 3;
      } else if (fluid) {
        const double h = -overlap;
        const double h_eff = EffectiveGap(h, lub);
        const double ai = ri + 0.5 * h_eff;
        const double aj = rj + 0.5 * h_eff;
        LubricationState s;
        s.normal = normal;
        s.gap = h;
        s.relative_velocity =
            LubricationSurfaceVelocity(vd[i], vd[j], wd[i], wd[j], ai, aj, normal);
        s.effective_radius = r_star;
        const LubricationForce f = LubricationPairForce(s, lub);
        FluidLoad& load_j = (j < spill_from ? fluid_load : spill_fluid_load)[j];
        fluid_force_i[lane] += f.force;
        load_j.force -= f.force;
        const Vec3 t = FusedCross(f.tangential, normal);
        fluid_torque_i[lane] += t * ai;
        load_j.torque += t * aj;
        lane = (lane + 1) & 3;
      }
    }
    force[i] += force_i;
    torque[i] += torque_i;
    if (fluid) {
      fluid_load[i].force +=
          (fluid_force_i[0] + fluid_force_i[1]) + (fluid_force_i[2] + fluid_force_i[3]);
      fluid_load[i].torque +=
          (fluid_torque_i[0] + fluid_torque_i[1]) + (fluid_torque_i[2] + fluid_torque_i[3]);
    }
  }
  sink.max_overlap_ratio = max_overlap_ratio;
  sink.max_overlap_particle = max_overlap_particle;
  sink.sliding += sliding;
}

bool Simulation::VectorKernelAvailable() { return VectorPairKernelAvailable(); }
int Simulation::WidestVectorLanes() { return WidestPairKernelLanes(); }

void Simulation::FillKernelParticles(KernelParticles& out) const {
  out.position = particles_.position.data();
  out.velocity = particles_.velocity.data();
  out.angular_velocity = particles_.angular_velocity.data();
  // Dampers see the velocities at the end of the step, springs the mid-step slip.
  out.damper_velocity = predict_velocities_ ? pass_->predicted_velocity.data() : out.velocity;
  out.damper_angular_velocity =
      predict_velocities_ ? pass_->predicted_angular_velocity.data() : out.angular_velocity;
  out.radius = particles_.radius.data();
  out.inv_mass = particles_.inv_mass.data();
  out.material = particles_.material.data();
  out.id = particles_.id.data();
  out.site = pass_->lane_records ? pass_->lane_sites.data() : nullptr;
  out.damper = pass_->lane_records ? pass_->lane_dampers.data() : nullptr;
}

void Simulation::ComputePairForcesVectorized(std::size_t row_begin, std::size_t row_end,
                                             ForceSink& sink) {
  PairKernelInput in;
  in.offsets = neighbors_.offsets().data();
  in.partners = neighbors_.partners().data();
  const std::vector<std::uint32_t>& sure = neighbors_.sure_begin();
  in.sure_begin = sure.empty() ? nullptr : sure.data();
  in.history = neighbors_.history().data();
  FillKernelParticles(in);
  in.params = pair_params_.data();
  in.material_count = materials_.size();
  in.force = sink.force;
  in.torque = sink.torque;
  if (config_.lubrication.enabled()) in.fluid = sink.fluid;
  in.spill = sink.spill;
  in.time_step = config_.time_step;
  in.lubrication = config_.lubrication;
  in.rotation = rotation_;
  in.predict = predict_velocities_;
  in.lanes = vector_lanes_;
  OpenHistories& open = pass_->open_histories[static_cast<std::size_t>(sink.block)];
  in.open_histories = &open.entries;
  in.next_open_histories = &open.next;
  in.open_histories_known = open.epoch == list_epoch_;
  PairKernelTotals totals{sink.max_overlap_ratio, sink.max_overlap_particle, sink.sliding};
  ComputePairForcesVector(in, row_begin, row_end, totals);
  open.entries.swap(open.next);
  open.epoch = list_epoch_;
  sink.max_overlap_ratio = totals.max_overlap_ratio;
  sink.max_overlap_particle = totals.max_overlap_particle;
  sink.sliding = totals.sliding;
}

}  // namespace gyrocomp::core
