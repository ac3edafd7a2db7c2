// The particle-wall force loop: each wall against the particles near it
// (wall_candidates.h). Accumulates each wall's load for the servo. With the
// vector kernel and dry walls the geometry stays here and the contact law
// runs in SIMD lanes (pair_kernel.h), with the same bits.
#include <algorithm>
#include <cmath>

#include "gyrocomp/core/simulation.h"
#include "engine/domain.h"
#include "engine/force_pass.h"
#include "kernels/pair_kernel.h"

namespace gyrocomp::core {

void Simulation::ComputeWallForces(std::size_t begin, std::size_t end, ForceSink& sink,
                                   std::vector<WallLoad>& loads) {
  Particles& p = particles_;
  const double dt = config_.time_step;
  const LubricationParams& lub = config_.lubrication;
  const bool fluid = lub.enabled() && lub.walls;
  // Dampers see the velocities at the end of the step, springs the mid-step slip.
  const std::vector<Vec3>& vd = predict_velocities_ ? pass_->predicted_velocity : p.velocity;
  const std::vector<Vec3>& wd =
      predict_velocities_ ? pass_->predicted_angular_velocity : p.angular_velocity;

  Vec3* force_out = sink.force;
  Vec3* torque_out = sink.torque;
  loads.assign(walls_.size(), WallLoad{});
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_.walls()[w];
    std::vector<Vec3>& history = walls_.history(w);
    Vec3 load;
    double normal_load = 0.0;
    double stiffness = 0.0;
    int contacts = 0;
    // This pass's share of the wall's candidates, in index order as before.
    const std::vector<std::uint32_t>& near = pass_->wall_candidates[w].particles;
    const auto first = std::lower_bound(near.begin(), near.end(), begin);
    const auto last = std::lower_bound(first, near.end(), end);
    // A split scene keeps each contact's terms for the ranks' sums in order.
    std::vector<WallTerm>* terms =
        domain_ ? &domain_->wall_terms[static_cast<std::size_t>(sink.block)][w] : nullptr;
    if (vector_kernel_ && !fluid) {
      // The same contacts and sums with the contact law in SIMD lanes.
      const std::uint32_t* from = near.data() + (first - near.begin());
      loads[w] = VectorWallContacts(w, from, from + (last - first), sink, terms);
      continue;
    }
    for (auto it = first; it != last; ++it) {
      const std::size_t i = *it;
      const double ri = p.radius[i];
      if (!NearWall(wall, p.position[i], ri, fluid ? lub.cutoff_max : 0.0)) {
        ClearTangentialHistory(history[i]);
        continue;
      }
      const WallContact wc = SphereWallContact(wall, p.position[i], ri);
      if (wc.overlap <= 0.0) {
        ClearTangentialHistory(history[i]);
        if (!fluid || wc.gap >= lub.cutoff_max) continue;
      }
      Vec3 force;
      WallTerm term;
      if (wc.overlap > 0.0) {
        // The contact point lies on the wall surface: lever arm R - delta.
        const double ai = ri - wc.overlap;
        const HertzMindlinParams& params = WallParams(p.material[i], w);
        ContactState c;
        c.normal = wc.normal;
        c.overlap = wc.overlap;
        c.slip = (p.velocity[i] - Cross(p.angular_velocity[i] * ai, wc.normal) - wc.wall_velocity) *
                 dt;
        c.relative_velocity = vd[i] - Cross(wd[i] * ai, wc.normal) - wc.wall_velocity;
        c.effective_radius = ri;
        c.effective_mass = p.Mass(i);
        const ContactForce f = HertzMindlinForce(c, params, history[i]);
        force = f.force;
        if (rotation_) torque_out[i] += Cross(f.tangential, wc.normal) * ai;
        sink.sliding += f.sliding ? 1 : 0;
        term.stiffness = HertzTangentStiffness(params.effective_youngs, ri, wc.overlap);
        stiffness += term.stiffness;
        ++contacts;
        const double ratio = wc.overlap / ri;
        term.contact = true;
        term.overlap_ratio = ratio;
        term.particle = p.id[i];
        if (ratio > sink.max_overlap_ratio) {
          sink.max_overlap_ratio = ratio;
          sink.max_overlap_particle = p.id[i];
        }
      }
      if (fluid) {
        const double h_eff = EffectiveGap(wc.gap, lub);
        const double ai = ri + 0.5 * h_eff;
        LubricationState s;
        s.normal = wc.normal;
        s.gap = wc.gap;
        s.relative_velocity = vd[i] - Cross(wd[i] * ai, wc.normal) - wc.wall_velocity;
        s.effective_radius = ri;
        const LubricationForce f = LubricationPairForce(s, lub);
        force += f.force;
        torque_out[i] += Cross(f.tangential, wc.normal) * ai;
      }
      force_out[i] += force;
      load -= force;
      normal_load += Dot(force, wc.normal);
      if (terms) {
        term.force = force;
        term.normal = Dot(force, wc.normal);
        terms->push_back(term);
      }
    }
    loads[w] = {load, normal_load, stiffness, contacts};
  }
}

WallLoad Simulation::VectorWallContacts(std::size_t w, const std::uint32_t* first,
                                        const std::uint32_t* last, ForceSink& sink,
                                        std::vector<WallTerm>* terms) {
  Particles& p = particles_;
  const Wall& wall = walls_.walls()[w];
  std::vector<Vec3>& history = walls_.history(w);
  WallKernelInput in;
  FillKernelParticles(in);
  in.params = walls_.params(w);
  in.material_count = materials_.size();
  in.history = history.data();
  in.force = sink.force;
  in.torque = sink.torque;
  in.time_step = config_.time_step;
  in.rotation = rotation_;
  in.lanes = vector_lanes_;
  in.keep_results = terms != nullptr;
  WallKernelTotals totals;
  totals.sliding = sink.sliding;
  totals.max_overlap_ratio = sink.max_overlap_ratio;
  totals.max_overlap_particle = sink.max_overlap_particle;
  WallContactBatch batch;
  // The batch's contacts, then (split) each one's terms, in the batch's order.
  auto compute = [&] {
    const std::size_t count = batch.count;
    ComputeWallContactsVector(in, batch, totals);
    if (!terms) return;
    for (std::size_t b = 0; b < count; ++b) {
      const std::size_t i = batch.particle[b];
      WallTerm t;
      t.force = {batch.fx[b], batch.fy[b], batch.fz[b]};
      t.normal = batch.normal_force[b];
      t.stiffness = batch.stiffness[b];
      t.overlap_ratio = batch.overlap[b] / p.radius[i];
      t.particle = p.id[i];
      t.contact = true;
      terms->push_back(t);
    }
  };
  for (const std::uint32_t* it = first; it != last; ++it) {
    const std::size_t i = *it;
    const double ri = p.radius[i];
    if (!NearWall(wall, p.position[i], ri, 0.0)) {
      ClearTangentialHistory(history[i]);
      continue;
    }
    const WallContact wc = SphereWallContact(wall, p.position[i], ri);
    if (wc.overlap <= 0.0) {
      ClearTangentialHistory(history[i]);
      continue;
    }
    const std::size_t b = batch.count++;
    batch.particle[b] = static_cast<std::uint32_t>(i);
    batch.nx[b] = wc.normal.x;
    batch.ny[b] = wc.normal.y;
    batch.nz[b] = wc.normal.z;
    batch.overlap[b] = wc.overlap;
    batch.vx[b] = wc.wall_velocity.x;
    batch.vy[b] = wc.wall_velocity.y;
    batch.vz[b] = wc.wall_velocity.z;
    if (batch.count == WallContactBatch::kCapacity) compute();
  }
  if (batch.count > 0) compute();
  sink.sliding = totals.sliding;
  sink.max_overlap_ratio = totals.max_overlap_ratio;
  sink.max_overlap_particle = totals.max_overlap_particle;
  return {totals.load, totals.normal_load, totals.stiffness, totals.contacts};
}

}  // namespace gyrocomp::core
