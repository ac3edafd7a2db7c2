#include "spec_conversion.h"

#include <cstdint>

namespace gyrocomp::server {
namespace {

core::Vec3 FromProto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

void ToProto(const core::Vec3& v, v1::Vec3* out) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}

// Each FromProto below starts from core's default-constructed struct and
// overwrites only what the message sets, so core owns every default.

core::Material FromProto(const v1::Material& m) {
  core::Material out;
  if (m.has_name()) out.name = m.name();
  if (m.has_youngs_modulus()) out.youngs_modulus = m.youngs_modulus();
  if (m.has_poisson_ratio()) out.poisson_ratio = m.poisson_ratio();
  if (m.has_density()) out.density = m.density();
  if (m.has_friction()) out.friction = m.friction();
  if (m.has_restitution()) out.restitution = m.restitution();
  return out;
}

core::ParticleSpec FromProto(const v1::Particle& p) {
  core::ParticleSpec out;
  out.radius = p.radius();
  out.material = p.material();
  out.position = FromProto(p.position());
  out.velocity = FromProto(p.velocity());
  out.angular_velocity = FromProto(p.angular_velocity());
  return out;
}

core::RandomFillSpec FromProto(const v1::RandomFill& f) {
  core::RandomFillSpec out;
  out.count = f.count();
  out.radius_min = f.radius_min();
  out.radius_max = f.radius_max();
  out.material = f.material();
  out.box_min = FromProto(f.box_min());
  out.box_max = FromProto(f.box_max());
  return out;
}

core::PlaneSpec FromProto(const v1::Plane& p) {
  core::PlaneSpec out;
  out.point = FromProto(p.point());
  if (p.has_normal()) out.normal = FromProto(p.normal());
  out.velocity = FromProto(p.velocity());
  out.material = p.material();
  if (p.has_friction()) out.friction = p.friction();
  out.target_pressure = p.target_pressure();
  out.area = p.area();
  out.mass = p.mass();
  if (p.has_damping_ratio()) out.damping_ratio = p.damping_ratio();
  return out;
}

core::CylinderSpec FromProto(const v1::Cylinder& c) {
  core::CylinderSpec out;
  out.center = FromProto(c.center());
  if (c.has_axis()) out.axis = FromProto(c.axis());
  out.radius = c.radius();
  out.angular_velocity = FromProto(c.angular_velocity());
  out.material = c.material();
  if (c.has_friction()) out.friction = c.friction();
  return out;
}

core::GuardConfig FromProto(const v1::Guards& g) {
  core::GuardConfig out;
  if (g.has_check_interval()) out.check_interval = g.check_interval();
  if (g.has_max_overlap_ratio()) out.max_overlap_ratio = g.max_overlap_ratio();
  out.domain_check = g.domain_check();
  out.domain_min = FromProto(g.domain_min());
  out.domain_max = FromProto(g.domain_max());
  if (g.has_energy_growth_fraction()) out.energy_growth_fraction = g.energy_growth_fraction();
  out.kinetic_energy_limit = g.kinetic_energy_limit();
  return out;
}

core::OutputSpec FromProto(const v1::Output& o) {
  core::OutputSpec out;
  out.trajectory_particles.assign(o.trajectory_particles().begin(), o.trajectory_particles().end());
  out.trajectory_interval = o.trajectory_interval();
  out.final_state = o.final_state();
  return out;
}

void ToProto(const core::ParticleState& s, v1::ParticleState* out) {
  out->set_id(s.id);
  out->set_time(s.time);
  ToProto(s.position, out->mutable_position());
  ToProto(s.velocity, out->mutable_velocity());
  ToProto(s.angular_velocity, out->mutable_angular_velocity());
}

void ToProto(const core::WallState& w, v1::WallState* out) {
  out->set_index(static_cast<std::int32_t>(w.index));
  ToProto(w.load, out->mutable_load());
  out->set_pressure(w.pressure);
  ToProto(w.point, out->mutable_point());
}

void ToProto(const core::ContactSummary& c, v1::ContactSummary* out) {
  out->set_particle_contacts(c.particle_contacts);
  out->set_wall_contacts(c.wall_contacts);
  out->set_sliding_contacts(c.sliding_contacts);
  out->set_coordination(c.coordination);
  out->set_max_overlap_ratio(c.max_overlap_ratio);
  out->set_mean_normal_force(c.mean_normal_force);
  out->set_max_normal_force(c.max_normal_force);
}

void ToProto(const core::Energies& e, v1::Energies* out) {
  out->set_translational(e.translational);
  out->set_rotational(e.rotational);
  out->set_gravitational(e.gravitational);
  out->set_elastic(e.elastic);
  out->set_kinetic(e.kinetic());
  out->set_total(e.total());
}

void ToProto(const core::TimeStepLimits& t, v1::TimeStepLimits* out) {
  out->set_rayleigh(t.rayleigh);
  out->set_impact(t.impact);
  out->set_loaded(t.loaded);
  out->set_lubrication(t.lubrication);
  out->set_time_step(t.time_step);
  out->set_binding(t.binding);
}

void ToProto(const core::RunStatistics& s, v1::RunStatistics* out) {
  out->set_steps(s.steps);
  out->set_particles(s.particles);
  out->set_simulated_time(s.simulated_time);
  out->set_wall_seconds(s.wall_seconds);
  out->set_ns_per_particle_step(s.ns_per_particle_step);
  out->set_neighbor_builds(s.neighbor_builds);
  ToProto(s.time_step, out->mutable_time_step());
}

void ToProto(const core::GuardTrip& g, v1::GuardTrip* out) {
  out->set_guard(g.guard);
  out->set_step(g.step);
  out->set_time(g.time);
  out->set_value(g.value);
  out->set_limit(g.limit);
  if (g.particle >= 0) out->set_particle(g.particle);  // core's -1: no one particle
  out->set_message(g.message);
}

}  // namespace

double MeanParticleDiameter(const v1::FreeScene& scene) {
  double diameter_sum = 0.0;
  double count = 0.0;
  for (const v1::Particle& p : scene.particles()) {
    diameter_sum += 2.0 * p.radius();
    count += 1.0;
  }
  if (scene.has_random_fill() && scene.random_fill().count() > 0) {
    const v1::RandomFill& fill = scene.random_fill();
    const double fill_count = fill.count();
    // Radii are uniform in [radius_min, radius_max]: the mean diameter is their sum.
    diameter_sum += fill_count * (fill.radius_min() + fill.radius_max());
    count += fill_count;
  }
  return count > 0.0 ? diameter_sum / count : 0.0;
}

core::LubricationParams LubricationFromProto(const v1::Lubrication& lubrication,
                                             double mean_diameter) {
  core::LubricationParams out;
  out.viscosity = lubrication.viscosity();
  out.cutoff_max = lubrication.has_cutoff_max() ? lubrication.cutoff_max() : mean_diameter;
  out.cutoff_min = lubrication.has_cutoff_min() ? lubrication.cutoff_min() : 0.1 * mean_diameter;
  out.walls = lubrication.walls();
  return out;
}

core::FreeSceneSpec FromProto(const v1::FreeScene& scene) {
  core::FreeSceneSpec spec;
  for (const v1::Material& m : scene.materials()) spec.materials.push_back(FromProto(m));
  for (const v1::Particle& p : scene.particles()) spec.particles.push_back(FromProto(p));
  if (scene.has_random_fill()) spec.random_fill = FromProto(scene.random_fill());
  for (const v1::Plane& p : scene.planes()) spec.planes.push_back(FromProto(p));
  for (const v1::Cylinder& c : scene.cylinders()) spec.cylinders.push_back(FromProto(c));
  spec.gravity = FromProto(scene.gravity());
  spec.duration = scene.duration();
  spec.time_step = scene.time_step();
  if (scene.has_rayleigh_fraction()) spec.rayleigh_fraction = scene.rayleigh_fraction();
  spec.impact_speed = scene.impact_speed();
  spec.skin = scene.skin();
  spec.lubrication = LubricationFromProto(scene.lubrication(), MeanParticleDiameter(scene));
  spec.guards = FromProto(scene.guards());
  if (scene.has_seed()) spec.seed = scene.seed();
  spec.output = FromProto(scene.output());
  return spec;
}

v1::FreeSceneResult ToProto(const core::FreeSceneResult& result) {
  v1::FreeSceneResult out;
  out.set_status(result.failure ? v1::FreeSceneResult::FAILED : v1::FreeSceneResult::SUCCEEDED);
  if (result.failure) ToProto(*result.failure, out.mutable_failure());
  for (const core::ParticleState& s : result.trajectory) ToProto(s, out.add_trajectory());
  for (const core::ParticleState& s : result.final_state) ToProto(s, out.add_final_state());
  for (const core::WallState& w : result.walls) ToProto(w, out.add_walls());
  ToProto(result.contacts, out.mutable_contacts());
  ToProto(result.initial_energy, out.mutable_initial_energy());
  ToProto(result.final_energy, out.mutable_final_energy());
  ToProto(result.statistics, out.mutable_statistics());
  return out;
}

}  // namespace gyrocomp::server
