#include "spec_conversion.h"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "gyratory_proto_fields.h"

#include "gradation_conversion.h"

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
  if (m.has_rolling_friction()) out.rolling_friction = m.rolling_friction();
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
  out.rigid = p.rigid();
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
  out.rigid = c.rigid();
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
  out.snapshot_times.assign(o.snapshot_times().begin(), o.snapshot_times().end());
  out.snapshot_interval = o.snapshot_interval();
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

void ToProto(const core::CompactionSample& s, v1::CompactionSample* out) {
  out->set_t(s.time);
  out->set_t_hat(s.t_hat);
  out->set_t_tilde(s.t_tilde);
  out->set_gyrations(s.gyrations);
  out->set_height(s.height);
  out->set_solid_fraction(s.solid_fraction);
  out->set_pressure(s.pressure);
  out->set_pressure_rms(s.pressure_rms);
  out->set_coordination(s.coordination);
  out->set_kinetic_energy(s.kinetic_energy);
  out->set_max_overlap_ratio(s.max_overlap_ratio);
  if (std::isfinite(s.core_solid_fraction)) out->set_core_solid_fraction(s.core_solid_fraction);
}

void ToProto(const core::GyrationRow& g, v1::GyrationRow* out) {
  out->set_gyration(g.gyration);
  out->set_t(g.time);
  out->set_height(g.height);
  out->set_solid_fraction(g.solid_fraction);
  out->set_air_voids_percent(g.air_voids_percent);
}

void ToProto(const core::ForceHistogram& h, v1::ForceHistogram* out) {
  out->set_t(h.time);
  out->set_mean_force(h.mean_force);
  out->set_contacts(h.contacts);
  out->mutable_edges()->Add(h.edges.begin(), h.edges.end());
  out->mutable_density()->Add(h.density.begin(), h.density.end());
  out->mutable_counts()->Add(h.counts.begin(), h.counts.end());
}

void ToProto(const core::TimeScales& t, v1::TimeScales* out) {
  out->set_shear_rate(t.shear_rate);
  out->set_shear_time(t.shear_time);
  out->set_viscous_time(t.viscous_time);
  out->set_inertial_time(t.inertial_time);
  out->set_viscous_number(t.viscous_number);
  out->set_inertial_number(t.inertial_number);
}

void ToProto(const core::analysis::ElasticCompaction& e, v1::ElasticCorrection* out) {
  out->set_overlap(e.overlap);
  out->set_overlap_ratio(e.overlap_ratio);
  out->set_delta_phi(e.delta_phi);
  out->set_monte_carlo_delta_phi(e.monte_carlo.value);
  out->set_monte_carlo_standard_error(e.monte_carlo.standard_error);
  out->set_monte_carlo_samples(e.monte_carlo.samples);
}

void ToProto(const core::analysis::FitResult& f, v1::CompactionFit* out) {
  out->set_law(core::analysis::LawName(f.law));
  out->set_converged(f.converged);
  out->set_message(f.message);
  for (const core::analysis::FitParameter& p : f.parameters) {
    v1::FitParameter* q = out->add_parameters();
    q->set_name(p.name);
    q->set_value(p.value);
    q->set_standard_error(p.standard_error);
    q->set_lower(p.lower);
    q->set_upper(p.upper);
  }
  out->set_rmse(f.rmse);
  out->set_r_squared(f.r_squared);
  out->set_aic(f.aic);
  out->set_points(static_cast<std::int64_t>(f.points));
  out->set_window_start(f.t_min);
  out->set_window_end(f.t_max);
  out->set_identifiable(f.identifiable);
  out->set_max_correlation(f.max_correlation);
  out->set_most_correlated(f.most_correlated);
}

void ToProto(const core::analysis::CreepSlope& c, v1::CreepSlope* out) {
  out->set_slope(c.slope);
  out->set_standard_error(c.standard_error);
  out->set_residual_autocorrelation(c.residual_autocorrelation);
  out->set_window_start(c.window_start);
  out->set_window_end(c.window_end);
  out->set_points(static_cast<std::int64_t>(c.points));
}

}  // namespace

void ToProto(const core::StageReport& r, v1::StageReport* out) {
  out->set_name(r.name);
  out->set_end_time(r.end_time);
  out->set_solid_fraction(r.solid_fraction);
  out->set_kinetic_energy(r.kinetic_energy);
  out->set_wall_seconds(r.wall_seconds);
  out->set_note(r.note);
}

core::StageReport FromProto(const v1::StageReport& r) {
  core::StageReport out;
  out.name = r.name();
  out.end_time = r.end_time();
  out.solid_fraction = r.solid_fraction();
  out.kinetic_energy = r.kinetic_energy();
  out.wall_seconds = r.wall_seconds();
  out.note = r.note();
  return out;
}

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
  if (scene.has_threads()) spec.threads = scene.threads();
  spec.output = FromProto(scene.output());
  return spec;
}

v1::FreeSceneResult ToProto(const core::FreeSceneResult& result) {
  v1::FreeSceneResult out;
  out.set_status(result.failure     ? v1::FreeSceneResult::FAILED
                 : result.cancelled ? v1::FreeSceneResult::CANCELLED
                                    : v1::FreeSceneResult::SUCCEEDED);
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

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

const google::protobuf::FieldDescriptor* FieldOf(const GyratoryProtoField& row) {
  return v1::GyratoryScene::descriptor()->FindFieldByName(row.proto);
}

// One row of the table from the message into core's spec. A field with
// presence (`optional` in spec.proto) left unset keeps core's default; one
// without presence always sets it (its 0 is core's default too: a test
// checks). Fields without a unit are copied, not multiplied by 1.
void ConvertField(const GyratoryProtoField& row, const v1::GyratoryScene& scene,
                  core::GyratorySpec& spec) {
  const google::protobuf::FieldDescriptor* field = FieldOf(row);
  const google::protobuf::Reflection* reflection = scene.GetReflection();
  if (field->has_presence() && !reflection->HasField(scene, field)) return;
  const auto si = [&](double value) {
    if (row.to_si == kPerMeanDiameter) return value * spec.mean_diameter;
    return row.to_si == 1.0 ? value : value * row.to_si;
  };
  std::visit(Overloaded{[&](double* v) { *v = si(reflection->GetDouble(scene, field)); },
                        [&](std::optional<double>* v) {
                          *v = si(reflection->GetDouble(scene, field));
                        },
                        [&](int* v) { *v = reflection->GetInt32(scene, field); },
                        [&](std::uint64_t* v) { *v = reflection->GetUInt64(scene, field); },
                        [&](bool* v) { *v = reflection->GetBool(scene, field); }},
             row.ref(spec));
}

// One row of core's spec into the effective message, in the API's unit, for
// a field the message leaves to its default.
void StateField(const GyratoryProtoField& row, core::GyratorySpec& spec, v1::GyratoryScene& out) {
  const google::protobuf::FieldDescriptor* field = FieldOf(row);
  const google::protobuf::Reflection* reflection = out.GetReflection();
  const double d = spec.mean_diameter;
  const auto api = [&](double si) {
    if (si == 0.0 && row.zero_means_d > 0.0) {
      return row.to_si == kPerMeanDiameter ? row.zero_means_d : row.zero_means_d * (d / row.to_si);
    }
    if (row.to_si == kPerMeanDiameter) return si / d;
    return row.to_si == 1.0 ? si : si / row.to_si;
  };
  std::visit(Overloaded{[&](double* v) { reflection->SetDouble(&out, field, api(*v)); },
                        // Unset (load_time): the run resolves it (tau_i / 4), so it stays unset.
                        [&](std::optional<double>* v) {
                          if (*v) reflection->SetDouble(&out, field, api(**v));
                        },
                        [&](int* v) { reflection->SetInt32(&out, field, *v); },
                        [&](std::uint64_t* v) { reflection->SetUInt64(&out, field, *v); },
                        [&](bool* v) { reflection->SetBool(&out, field, *v); }},
             row.ref(spec));
}

v1::Material MaterialToProto(const core::Material& m) {
  v1::Material out;
  out.set_name(m.name);
  out.set_youngs_modulus(m.youngs_modulus);
  out.set_poisson_ratio(m.poisson_ratio);
  out.set_density(m.density);
  out.set_friction(m.friction);
  out.set_restitution(m.restitution);
  return out;
}

}  // namespace

core::GyratorySpec FromProto(const v1::GyratoryScene& scene) {
  core::GyratorySpec spec;
  // The scalar fields by the table, mean_diameter_mm and size_spread first
  // (others are multiples of d); a gradation sets d after them.
  for (const GyratoryProtoField& row : GyratoryProtoFields()) {
    if (row.pair) continue;
    ConvertField(row, scene, spec);
    if (std::string_view(row.proto) == "size_spread") GradationFromProto(scene, spec);
  }
  if (scene.has_material()) spec.material = FromProto(scene.material());
  // Multiples of the (converted) mean diameter. Neither set: core's default
  // (0, meaning kDefaultLubricationCutoff...D d). One set: the other takes
  // that default here, since core checks the pair together once either is
  // non-zero.
  if (scene.has_lubrication_cutoff_max_d() || scene.has_lubrication_cutoff_min_d()) {
    const double max_d = scene.has_lubrication_cutoff_max_d() ? scene.lubrication_cutoff_max_d()
                                                              : core::kDefaultLubricationCutoffMaxD;
    const double min_d = scene.has_lubrication_cutoff_min_d() ? scene.lubrication_cutoff_min_d()
                                                              : core::kDefaultLubricationCutoffMinD;
    spec.lubrication.cutoff_max = max_d * spec.mean_diameter;
    spec.lubrication.cutoff_min = min_d * spec.mean_diameter;
  }
  spec.histogram_times.assign(scene.histogram_times().begin(), scene.histogram_times().end());
  spec.snapshot_times.assign(scene.snapshot_times().begin(), scene.snapshot_times().end());
  spec.guards = FromProto(scene.guards());
  return spec;
}

v1::GyratoryScene EffectiveGyratory(const v1::GyratoryScene& scene) {
  return EffectiveGyratory(scene, FromProto(scene));
}

v1::GyratoryScene EffectiveGyratory(const v1::GyratoryScene& scene,
                                    const core::GyratorySpec& converted) {
  core::GyratorySpec spec = converted;  // the table's refs write through a copy
  v1::GyratoryScene out = scene;
  const google::protobuf::Reflection* reflection = scene.GetReflection();
  for (const GyratoryProtoField& row : GyratoryProtoFields()) {
    const google::protobuf::FieldDescriptor* field = FieldOf(row);
    // As written where the message sets it: the same value, not a round trip.
    const bool written = field->has_presence() ? reflection->HasField(scene, field)
                                               : (row.zero_means_d == 0.0 ||
                                                  reflection->GetDouble(scene, field) != 0.0);
    if (!written) StateField(row, spec, out);
  }
  // Negative: the material's friction, which is what the walls then use.
  if (!scene.has_wall_friction() && spec.wall_friction < 0.0) {
    out.set_wall_friction(spec.material.friction);
  }
  // The material's defaults, under what the message sets.
  v1::Material material = MaterialToProto(spec.material);
  material.MergeFrom(scene.material());
  *out.mutable_material() = material;
  return out;
}

core::FieldDisplays GyratoryFieldDisplays(const core::GyratorySpec& spec) {
  // The cut-offs are multiples of d; with d itself out of range, show metres.
  const bool have_d = spec.mean_diameter > 0.0 && std::isfinite(spec.mean_diameter);
  const double per_d = have_d ? 1.0 / spec.mean_diameter : 1.0;
  const std::string d_unit = have_d ? "d" : "m";
  core::FieldDisplays displays;
  for (const GyratoryProtoField& row : GyratoryProtoFields()) {
    if (row.to_si == kPerMeanDiameter) {
      displays[row.core] = {row.proto, per_d, d_unit};
    } else {
      displays[row.core] = {row.proto, 1.0 / row.to_si, row.unit};
    }
  }
  AddGradationFieldDisplays(displays);
  return displays;
}

std::vector<core::Violation> ValidateGyratoryScene(const v1::GyratoryScene& scene) {
  const core::GyratorySpec spec = FromProto(scene);
  std::vector<core::Violation> out = GradationSceneViolations(scene);
  const std::vector<core::Violation> core_violations =
      core::ValidateGyratory(spec, "gyratory", GyratoryFieldDisplays(spec));
  out.insert(out.end(), core_violations.begin(), core_violations.end());
  return out;
}

v1::CompactionSample ToProto(const core::CompactionSample& sample) {
  v1::CompactionSample out;
  ToProto(sample, &out);
  return out;
}

v1::GyratoryResult ToProto(const core::GyratoryResult& result,
                           const core::analysis::CompactionAnalysis* analysis) {
  v1::GyratoryResult out;
  if (result.failure) {
    out.set_status(v1::GyratoryResult::FAILED);
    ToProto(*result.failure, out.mutable_failure());
  } else if (result.stop_reason == "cancelled") {
    out.set_status(v1::GyratoryResult::CANCELLED);
  } else {
    out.set_status(v1::GyratoryResult::SUCCEEDED);
  }
  out.set_stop_reason(result.stop_reason);
  for (std::size_t k = 0; k < result.samples.size(); ++k) {
    v1::CompactionSample* sample = out.add_samples();
    ToProto(result.samples[k], sample);
    if (analysis != nullptr && k < analysis->visco_plastic.size()) {
      sample->set_visco_plastic_solid_fraction(analysis->visco_plastic[k]);
    }
  }
  for (const core::GyrationRow& g : result.gyrations) ToProto(g, out.add_gyrations());
  for (const core::StageReport& r : result.stages) ToProto(r, out.add_stages());
  for (const core::ForceHistogram& h : result.histograms) ToProto(h, out.add_histograms());
  ToProto(result.time_scales, out.mutable_time_scales());
  if (analysis != nullptr) {
    ToProto(analysis->elastic, out.mutable_elastic());
    v1::CompactionFits* fits = out.mutable_fits();
    for (const core::analysis::FitResult& f : analysis->fits.fits) ToProto(f, fits->add_laws());
    fits->set_best(analysis->fits.best);
    fits->set_fit_start(analysis->fit_start);
    ToProto(analysis->per_gyration, fits->mutable_per_gyration());
    ToProto(analysis->creep, fits->mutable_creep());
    if (analysis->core_creep.valid()) ToProto(analysis->core_creep, fits->mutable_core_creep());
  }
  out.set_particle_count(result.particle_count);
  out.set_mold_diameter(result.mold_diameter);
  out.set_youngs_modulus(result.youngs_modulus);
  ToProto(result.statistics, out.mutable_statistics());
  FinesToProto(result, &out);
  return out;
}

}  // namespace gyrocomp::server
