// FromProto / ToProto: every proto field reaches core (and back), and an
// unset field takes core's default.
#include "spec_conversion.h"

#include <gmock/gmock.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "gradation_fixture.h"

namespace gyrocomp::server {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

void Set(v1::Vec3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

void ExpectVec(const core::Vec3& v, double x, double y, double z) {
  EXPECT_DOUBLE_EQ(v.x, x);
  EXPECT_DOUBLE_EQ(v.y, y);
  EXPECT_DOUBLE_EQ(v.z, z);
}

// Every field set to a distinct value that is not its default.
v1::FreeScene EveryFieldSet() {
  v1::FreeScene s;
  v1::Material* m = s.add_materials();
  m->set_name("glass");
  m->set_youngs_modulus(63e9);
  m->set_poisson_ratio(0.23);
  m->set_density(2500.0);
  m->set_friction(0.31);
  m->set_restitution(0.9);
  m->set_rolling_friction(0.05);

  v1::Particle* p = s.add_particles();
  p->set_radius(1e-3);
  p->set_material(1);
  Set(p->mutable_position(), 1, 2, 3);
  Set(p->mutable_velocity(), 4, 5, 6);
  Set(p->mutable_angular_velocity(), 7, 8, 9);

  v1::RandomFill* f = s.mutable_random_fill();
  f->set_count(10);
  f->set_radius_min(2e-3);
  f->set_radius_max(4e-3);
  f->set_material(2);
  Set(f->mutable_box_min(), -1, -2, -3);
  Set(f->mutable_box_max(), 10, 20, 30);

  v1::Plane* w = s.add_planes();
  Set(w->mutable_point(), 0.1, 0.2, 0.3);
  Set(w->mutable_normal(), 0, 1, 0);
  Set(w->mutable_velocity(), 0.4, 0.5, 0.6);
  w->set_material(3);
  w->set_friction(0.7);
  w->set_target_pressure(1e5);
  w->set_area(0.01);
  w->set_mass(2.0);
  w->set_damping_ratio(0.8);
  w->set_rigid(true);

  v1::Cylinder* c = s.add_cylinders();
  Set(c->mutable_center(), 1.1, 1.2, 1.3);
  Set(c->mutable_axis(), 1, 0, 0);
  c->set_radius(0.05);
  Set(c->mutable_angular_velocity(), 0, 0, 3.14);
  c->set_material(4);
  c->set_friction(0.45);
  c->set_rigid(true);

  Set(s.mutable_gravity(), 0, 0, -9.81);
  s.set_duration(0.5);
  s.set_time_step(1e-7);
  s.set_rayleigh_fraction(0.1);
  s.set_impact_speed(2.5);
  s.set_skin(1e-4);

  v1::Lubrication* l = s.mutable_lubrication();
  l->set_viscosity(0.1);
  l->set_cutoff_max(5e-4);
  l->set_cutoff_min(5e-5);
  l->set_walls(true);

  v1::Guards* g = s.mutable_guards();
  g->set_check_interval(50);
  g->set_max_overlap_ratio(0.02);
  g->set_domain_check(true);
  Set(g->mutable_domain_min(), -5, -6, -7);
  Set(g->mutable_domain_max(), 5, 6, 7);
  g->set_energy_growth_fraction(0.25);
  g->set_kinetic_energy_limit(3.0);

  s.set_seed(42);
  s.set_threads(2);
  v1::Output* o = s.mutable_output();
  o->add_trajectory_particles(0);
  o->add_trajectory_particles(7);
  o->set_trajectory_interval(1e-3);
  o->set_final_state(true);
  o->add_snapshot_times(2e-3);
  o->set_snapshot_interval(5e-3);
  return s;
}

// Fails for any field, at any depth, that `m` leaves unset or at zero: a
// field added to the proto breaks this test until EveryFieldSet (and the
// checks below) cover it. A Vec3 only needs to be present (its components
// are converted by one function and may well be zero).
void ExpectEveryFieldSet(const Message& m, const std::string& path) {
  const auto* descriptor = m.GetDescriptor();
  const auto* reflection = m.GetReflection();
  for (int k = 0; k < descriptor->field_count(); ++k) {
    const FieldDescriptor* field = descriptor->field(k);
    const std::string name = path + "." + field->name();
    if (field->is_repeated()) {
      ASSERT_GT(reflection->FieldSize(m, field), 0) << name;
      if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
        for (int i = 0; i < reflection->FieldSize(m, field); ++i) {
          ExpectEveryFieldSet(reflection->GetRepeatedMessage(m, field, i),
                              name + "[" + std::to_string(i) + "]");
        }
      }
      continue;
    }
    // HasField: presence for messages and `optional`; non-zero for the rest.
    EXPECT_TRUE(reflection->HasField(m, field)) << name;
    const bool is_vec3 = field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE &&
                         field->message_type() == v1::Vec3::descriptor();
    if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && !is_vec3 &&
        reflection->HasField(m, field)) {
      ExpectEveryFieldSet(reflection->GetMessage(m, field), name);
    }
  }
}

TEST(FromProtoTest, FixtureSetsEveryField) { ExpectEveryFieldSet(EveryFieldSet(), "free_scene"); }

TEST(FromProtoTest, EveryFieldReachesCore) {
  const core::FreeSceneSpec s = FromProto(EveryFieldSet());

  ASSERT_EQ(s.materials.size(), 1u);
  const core::Material& m = s.materials[0];
  EXPECT_EQ(m.name, "glass");
  EXPECT_DOUBLE_EQ(m.youngs_modulus, 63e9);
  EXPECT_DOUBLE_EQ(m.poisson_ratio, 0.23);
  EXPECT_DOUBLE_EQ(m.density, 2500.0);
  EXPECT_DOUBLE_EQ(m.friction, 0.31);
  EXPECT_DOUBLE_EQ(m.restitution, 0.9);
  EXPECT_DOUBLE_EQ(m.rolling_friction, 0.05);

  ASSERT_EQ(s.particles.size(), 1u);
  const core::ParticleSpec& p = s.particles[0];
  EXPECT_DOUBLE_EQ(p.radius, 1e-3);
  EXPECT_EQ(p.material, 1);
  ExpectVec(p.position, 1, 2, 3);
  ExpectVec(p.velocity, 4, 5, 6);
  ExpectVec(p.angular_velocity, 7, 8, 9);

  ASSERT_TRUE(s.random_fill.has_value());
  const core::RandomFillSpec& f = *s.random_fill;
  EXPECT_EQ(f.count, 10);
  EXPECT_DOUBLE_EQ(f.radius_min, 2e-3);
  EXPECT_DOUBLE_EQ(f.radius_max, 4e-3);
  EXPECT_EQ(f.material, 2);
  ExpectVec(f.box_min, -1, -2, -3);
  ExpectVec(f.box_max, 10, 20, 30);

  ASSERT_EQ(s.planes.size(), 1u);
  const core::PlaneSpec& w = s.planes[0];
  ExpectVec(w.point, 0.1, 0.2, 0.3);
  ExpectVec(w.normal, 0, 1, 0);
  ExpectVec(w.velocity, 0.4, 0.5, 0.6);
  EXPECT_EQ(w.material, 3);
  EXPECT_DOUBLE_EQ(w.friction, 0.7);
  EXPECT_DOUBLE_EQ(w.target_pressure, 1e5);
  EXPECT_DOUBLE_EQ(w.area, 0.01);
  EXPECT_DOUBLE_EQ(w.mass, 2.0);
  EXPECT_DOUBLE_EQ(w.damping_ratio, 0.8);
  EXPECT_TRUE(w.rigid);

  ASSERT_EQ(s.cylinders.size(), 1u);
  const core::CylinderSpec& c = s.cylinders[0];
  ExpectVec(c.center, 1.1, 1.2, 1.3);
  ExpectVec(c.axis, 1, 0, 0);
  EXPECT_DOUBLE_EQ(c.radius, 0.05);
  ExpectVec(c.angular_velocity, 0, 0, 3.14);
  EXPECT_EQ(c.material, 4);
  EXPECT_DOUBLE_EQ(c.friction, 0.45);
  EXPECT_TRUE(c.rigid);

  ExpectVec(s.gravity, 0, 0, -9.81);
  EXPECT_DOUBLE_EQ(s.duration, 0.5);
  EXPECT_DOUBLE_EQ(s.time_step, 1e-7);
  EXPECT_DOUBLE_EQ(s.rayleigh_fraction, 0.1);
  EXPECT_DOUBLE_EQ(s.impact_speed, 2.5);
  EXPECT_DOUBLE_EQ(s.skin, 1e-4);

  EXPECT_DOUBLE_EQ(s.lubrication.viscosity, 0.1);
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_max, 5e-4);
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_min, 5e-5);
  EXPECT_TRUE(s.lubrication.walls);

  EXPECT_EQ(s.guards.check_interval, 50);
  EXPECT_DOUBLE_EQ(s.guards.max_overlap_ratio, 0.02);
  EXPECT_TRUE(s.guards.domain_check);
  ExpectVec(s.guards.domain_min, -5, -6, -7);
  ExpectVec(s.guards.domain_max, 5, 6, 7);
  EXPECT_DOUBLE_EQ(s.guards.energy_growth_fraction, 0.25);
  EXPECT_DOUBLE_EQ(s.guards.kinetic_energy_limit, 3.0);

  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.output.trajectory_particles, (std::vector<std::int64_t>{0, 7}));
  EXPECT_DOUBLE_EQ(s.output.trajectory_interval, 1e-3);
  EXPECT_TRUE(s.output.final_state);
  EXPECT_EQ(s.output.snapshot_times, (std::vector<double>{2e-3}));
  EXPECT_DOUBLE_EQ(s.output.snapshot_interval, 5e-3);
}

TEST(FromProtoTest, UnsetFieldsTakeCoreDefaults) {
  v1::FreeScene scene;
  scene.add_materials();
  scene.add_particles()->set_radius(1e-3);
  scene.add_planes();
  scene.add_cylinders();
  const core::FreeSceneSpec s = FromProto(scene);
  const core::FreeSceneSpec defaults;

  const core::Material material;
  EXPECT_EQ(s.materials[0].name, material.name);
  EXPECT_EQ(s.materials[0].youngs_modulus, material.youngs_modulus);
  EXPECT_EQ(s.materials[0].poisson_ratio, material.poisson_ratio);
  EXPECT_EQ(s.materials[0].density, material.density);
  EXPECT_EQ(s.materials[0].friction, material.friction);
  EXPECT_EQ(s.materials[0].restitution, material.restitution);

  const core::PlaneSpec plane;
  EXPECT_EQ(s.planes[0].normal, plane.normal);
  EXPECT_EQ(s.planes[0].friction, plane.friction);
  EXPECT_EQ(s.planes[0].damping_ratio, plane.damping_ratio);
  const core::CylinderSpec cylinder;
  EXPECT_EQ(s.cylinders[0].axis, cylinder.axis);
  EXPECT_EQ(s.cylinders[0].friction, cylinder.friction);

  EXPECT_FALSE(s.random_fill.has_value());
  EXPECT_EQ(s.gravity, defaults.gravity);
  EXPECT_EQ(s.time_step, defaults.time_step);
  EXPECT_EQ(s.rayleigh_fraction, defaults.rayleigh_fraction);
  EXPECT_EQ(s.impact_speed, defaults.impact_speed);
  EXPECT_EQ(s.skin, defaults.skin);
  EXPECT_EQ(s.seed, defaults.seed);
  EXPECT_EQ(s.threads, 1);
  EXPECT_EQ(s.lubrication.viscosity, 0.0);
  EXPECT_FALSE(s.lubrication.walls);

  const core::GuardConfig guards;
  EXPECT_EQ(s.guards.check_interval, guards.check_interval);
  EXPECT_EQ(s.guards.max_overlap_ratio, guards.max_overlap_ratio);
  EXPECT_EQ(s.guards.domain_check, guards.domain_check);
  EXPECT_EQ(s.guards.energy_growth_fraction, guards.energy_growth_fraction);
  EXPECT_EQ(s.guards.kinetic_energy_limit, guards.kinetic_energy_limit);

  EXPECT_TRUE(s.output.trajectory_particles.empty());
  EXPECT_EQ(s.output.trajectory_interval, 0.0);
  EXPECT_FALSE(s.output.final_state);
}

// An `optional` field set to zero is the user's zero, not "unset", so that
// validation can reject it rather than silently using the default.
TEST(FromProtoTest, ExplicitZeroIsKept) {
  v1::FreeScene scene;
  scene.set_rayleigh_fraction(0.0);
  scene.set_seed(0);
  scene.add_materials()->set_restitution(0.0);
  scene.mutable_guards()->set_check_interval(0);
  const core::FreeSceneSpec s = FromProto(scene);
  EXPECT_EQ(s.rayleigh_fraction, 0.0);
  EXPECT_EQ(s.seed, 0u);
  EXPECT_EQ(s.materials[0].restitution, 0.0);
  EXPECT_EQ(s.guards.check_interval, 0);
}

TEST(MeanParticleDiameterTest, WeightsParticlesAndFillByCount) {
  v1::FreeScene scene;
  EXPECT_EQ(MeanParticleDiameter(scene), 0.0);
  scene.add_particles()->set_radius(1e-3);
  scene.add_particles()->set_radius(2e-3);
  EXPECT_DOUBLE_EQ(MeanParticleDiameter(scene), 3e-3);
  // Two more, radii uniform in [1, 3] mm: mean diameter 4 mm.
  v1::RandomFill* fill = scene.mutable_random_fill();
  fill->set_count(2);
  fill->set_radius_min(1e-3);
  fill->set_radius_max(3e-3);
  EXPECT_DOUBLE_EQ(MeanParticleDiameter(scene), (2e-3 + 4e-3 + 2 * 4e-3) / 4.0);
}

TEST(LubricationFromProtoTest, UnsetCutoffsFollowTheMeanDiameter) {
  v1::FreeScene scene;
  scene.add_particles()->set_radius(1e-3);
  scene.add_particles()->set_radius(2e-3);
  scene.mutable_lubrication()->set_viscosity(0.1);
  const core::FreeSceneSpec s = FromProto(scene);
  EXPECT_DOUBLE_EQ(s.lubrication.viscosity, 0.1);
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_max, 3e-3);
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_min, 3e-4);
}

TEST(LubricationFromProtoTest, SetCutoffsAreKeptEachOnItsOwn) {
  v1::Lubrication lubrication;
  lubrication.set_cutoff_min(1e-5);
  core::LubricationParams p = LubricationFromProto(lubrication, 2e-3);
  EXPECT_DOUBLE_EQ(p.cutoff_max, 2e-3);
  EXPECT_DOUBLE_EQ(p.cutoff_min, 1e-5);
  lubrication.clear_cutoff_min();
  lubrication.set_cutoff_max(1e-3);
  p = LubricationFromProto(lubrication, 2e-3);
  EXPECT_DOUBLE_EQ(p.cutoff_max, 1e-3);
  EXPECT_DOUBLE_EQ(p.cutoff_min, 2e-4);
}

core::FreeSceneResult SomeResult() {
  core::FreeSceneResult r;
  r.trajectory.push_back({0, 0.0, {1, 2, 3}, {4, 5, 6}, {7, 8, 9}});
  r.trajectory.push_back({1, 0.0, {-1, -2, -3}, {-4, -5, -6}, {-7, -8, -9}});
  r.final_state.push_back({1, 0.5, {0.1, 0.2, 0.3}, {0.4, 0.5, 0.6}, {0.7, 0.8, 0.9}});
  r.walls.push_back({2, {0, 0, -3.5}, 1e5, {0, 0, 0.01}});
  r.contacts = {11, 12, 13, 4.4, 0.015, 0.25, 1.5};
  r.initial_energy = {1.0, 2.0, 3.0, 4.0};
  r.final_energy = {0.5, 0.25, -1.0, 0.125};
  r.statistics.steps = 1000;
  r.statistics.particles = 2;
  r.statistics.simulated_time = 0.5;
  r.statistics.wall_seconds = 0.01;
  r.statistics.ns_per_particle_step = 5.0;
  r.statistics.neighbor_builds = 3;
  r.statistics.time_step = {1e-7, 2e-7, 3e-7, 4e-7, 1e-7, "rayleigh"};
  return r;
}

TEST(ToProtoTest, EveryFieldReachesTheMessage) {
  const v1::FreeSceneResult r = ToProto(SomeResult());
  EXPECT_EQ(r.status(), v1::FreeSceneResult::SUCCEEDED);
  EXPECT_FALSE(r.has_failure());

  ASSERT_EQ(r.trajectory_size(), 2);
  EXPECT_EQ(r.trajectory(1).id(), 1);
  EXPECT_EQ(r.trajectory(1).position().z(), -3.0);
  EXPECT_EQ(r.trajectory(1).velocity().y(), -5.0);
  EXPECT_EQ(r.trajectory(1).angular_velocity().x(), -7.0);
  ASSERT_EQ(r.final_state_size(), 1);
  EXPECT_EQ(r.final_state(0).time(), 0.5);
  EXPECT_EQ(r.final_state(0).velocity().z(), 0.6);

  ASSERT_EQ(r.walls_size(), 1);
  EXPECT_EQ(r.walls(0).index(), 2);
  EXPECT_EQ(r.walls(0).load().z(), -3.5);
  EXPECT_EQ(r.walls(0).pressure(), 1e5);
  EXPECT_EQ(r.walls(0).point().z(), 0.01);

  EXPECT_EQ(r.contacts().particle_contacts(), 11);
  EXPECT_EQ(r.contacts().wall_contacts(), 12);
  EXPECT_EQ(r.contacts().sliding_contacts(), 13);
  EXPECT_EQ(r.contacts().coordination(), 4.4);
  EXPECT_EQ(r.contacts().max_overlap_ratio(), 0.015);
  EXPECT_EQ(r.contacts().mean_normal_force(), 0.25);
  EXPECT_EQ(r.contacts().max_normal_force(), 1.5);

  EXPECT_EQ(r.initial_energy().translational(), 1.0);
  EXPECT_EQ(r.initial_energy().rotational(), 2.0);
  EXPECT_EQ(r.initial_energy().gravitational(), 3.0);
  EXPECT_EQ(r.initial_energy().elastic(), 4.0);
  EXPECT_EQ(r.initial_energy().kinetic(), 3.0);
  EXPECT_EQ(r.initial_energy().total(), 10.0);
  EXPECT_EQ(r.final_energy().total(), -0.125);

  const v1::RunStatistics& st = r.statistics();
  EXPECT_EQ(st.steps(), 1000);
  EXPECT_EQ(st.particles(), 2);
  EXPECT_EQ(st.simulated_time(), 0.5);
  EXPECT_EQ(st.wall_seconds(), 0.01);
  EXPECT_EQ(st.ns_per_particle_step(), 5.0);
  EXPECT_EQ(st.neighbor_builds(), 3u);
  EXPECT_EQ(st.time_step().rayleigh(), 1e-7);
  EXPECT_EQ(st.time_step().impact(), 2e-7);
  EXPECT_EQ(st.time_step().loaded(), 3e-7);
  EXPECT_EQ(st.time_step().lubrication(), 4e-7);
  EXPECT_EQ(st.time_step().time_step(), 1e-7);
  EXPECT_EQ(st.time_step().binding(), "rayleigh");
}

TEST(ToProtoTest, AFailureMakesTheStatusFailed) {
  core::FreeSceneResult result = SomeResult();
  result.failure = core::GuardTrip{"overlap", 200, 2e-5, 0.3, 0.05, 1, "too much overlap"};
  const v1::FreeSceneResult r = ToProto(result);
  EXPECT_EQ(r.status(), v1::FreeSceneResult::FAILED);
  ASSERT_TRUE(r.has_failure());
  EXPECT_EQ(r.failure().guard(), "overlap");
  EXPECT_EQ(r.failure().step(), 200);
  EXPECT_EQ(r.failure().time(), 2e-5);
  EXPECT_EQ(r.failure().value(), 0.3);
  EXPECT_EQ(r.failure().limit(), 0.05);
  ASSERT_TRUE(r.failure().has_particle());
  EXPECT_EQ(r.failure().particle(), 1);
  EXPECT_EQ(r.failure().message(), "too much overlap");
}

TEST(ToProtoTest, NoParticleToBlameLeavesParticleUnset) {
  core::FreeSceneResult result;
  result.failure = core::GuardTrip{"energy_growth", 400, 4e-5, 2.0, 1.0, -1, "energy grew"};
  EXPECT_FALSE(ToProto(result).failure().has_particle());
}

// ---------------------------------------------------------------------------
// The gyratory scene.

// Every field set to a distinct value that is not its default, in the
// message's units.
v1::GyratoryScene EveryGyratoryFieldSet() {
  v1::GyratoryScene g;
  g.set_mean_diameter_mm(3.0);
  g.set_size_spread(0.1);
  v1::Material* m = g.mutable_material();
  m->set_name("glass");
  m->set_youngs_modulus(63e9);
  m->set_poisson_ratio(0.23);
  m->set_density(2500.0);
  m->set_friction(0.31);
  m->set_restitution(0.9);
  m->set_rolling_friction(0.05);
  g.set_wall_friction(0.4);
  g.set_particle_count(777);
  g.set_fill_height_mm(45.0);

  g.set_mold_diameter_mm(70.0);
  g.set_tilt_deg(1.25);
  g.set_speed_rpm(90.0);
  g.set_pressure_kpa(600.0);

  g.set_viscosity_cp(250.0);
  g.set_lubrication_cutoff_max_d(0.5);
  g.set_lubrication_cutoff_min_d(0.02);
  g.set_lubrication_walls(true);
  g.set_lubrication_single_precision(true);

  g.set_rayleigh_fraction(0.3);
  g.set_time_step(2e-7);
  g.set_stiffness_scale(0.05);
  g.set_skin(3e-4);
  g.set_seed(99);
  g.set_threads(2);

  g.set_duration(2.5);
  g.set_gyrations(40.0);
  g.set_target_solid_fraction(0.63);

  g.set_settle_energy_ratio(1e-5);
  g.set_settle_max_time(1.5);
  g.set_settle_in_fluid(true);
  g.set_tilt_time(0.05);
  g.set_load_time(0.03);
  g.set_plate_mass(0.8);
  g.set_plate_damping_ratio(0.7);

  g.set_sample_interval(0.004);
  g.set_samples_per_decade(8);
  g.set_core_margin_d(1.5);
  g.add_histogram_times(0.5);
  g.add_histogram_times(1.5);
  g.set_histogram_bins(30);
  g.add_snapshot_times(0.25);
  g.set_snapshot_interval(0.1);
  g.set_snapshot_stages(true);

  v1::Guards* guards = g.mutable_guards();
  guards->set_check_interval(50);
  guards->set_max_overlap_ratio(0.02);
  guards->set_domain_check(true);
  Set(guards->mutable_domain_min(), -5, -6, -7);
  Set(guards->mutable_domain_max(), 5, 6, 7);
  guards->set_energy_growth_fraction(0.25);
  guards->set_kinetic_energy_limit(3.0);
  return g;
}

TEST(GyratoryFromProtoTest, FixtureSetsEveryField) {
  // The gradation excludes mean_diameter_mm and size_spread, so its fields
  // are checked apart (gradation_conversion_test.cc).
  ExpectEveryFieldSet(WithGradation(EveryGyratoryFieldSet()), "gyratory");
}

TEST(GyratoryFromProtoTest, EveryFieldReachesCoreInSIUnits) {
  const core::GyratorySpec s = FromProto(EveryGyratoryFieldSet());

  EXPECT_DOUBLE_EQ(s.mean_diameter, 3e-3);  // mm -> m
  EXPECT_DOUBLE_EQ(s.size_spread, 0.1);
  EXPECT_EQ(s.material.name, "glass");
  EXPECT_DOUBLE_EQ(s.material.youngs_modulus, 63e9);
  EXPECT_DOUBLE_EQ(s.material.poisson_ratio, 0.23);
  EXPECT_DOUBLE_EQ(s.material.density, 2500.0);
  EXPECT_DOUBLE_EQ(s.material.friction, 0.31);
  EXPECT_DOUBLE_EQ(s.material.restitution, 0.9);
  EXPECT_DOUBLE_EQ(s.material.rolling_friction, 0.05);
  EXPECT_DOUBLE_EQ(s.wall_friction, 0.4);
  EXPECT_EQ(s.particle_count, 777);
  EXPECT_DOUBLE_EQ(s.fill_height, 0.045);  // mm -> m

  EXPECT_DOUBLE_EQ(s.mold_diameter, 0.07);                    // mm -> m
  EXPECT_DOUBLE_EQ(s.tilt, 1.25 * std::numbers::pi / 180.0);  // deg -> rad
  EXPECT_DOUBLE_EQ(s.gyration_speed, 1.5);                    // rpm -> rev/s
  EXPECT_DOUBLE_EQ(s.pressure, 6e5);                          // kPa -> Pa

  EXPECT_DOUBLE_EQ(s.lubrication.viscosity, 0.25);     // cP -> Pa s
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_max, 1.5e-3);  // 0.5 d, d = 3 mm
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_min, 6e-5);    // 0.02 d
  EXPECT_TRUE(s.lubrication.walls);
  EXPECT_TRUE(s.lubrication.single_precision);

  EXPECT_DOUBLE_EQ(s.rayleigh_fraction, 0.3);
  EXPECT_DOUBLE_EQ(s.time_step, 2e-7);
  EXPECT_DOUBLE_EQ(s.stiffness_scale, 0.05);
  EXPECT_DOUBLE_EQ(s.skin, 3e-4);
  EXPECT_EQ(s.seed, 99u);
  EXPECT_EQ(s.threads, 2);

  EXPECT_DOUBLE_EQ(s.duration, 2.5);
  EXPECT_DOUBLE_EQ(s.gyrations, 40.0);
  EXPECT_DOUBLE_EQ(s.target_solid_fraction, 0.63);

  EXPECT_DOUBLE_EQ(s.settle_energy_ratio, 1e-5);
  EXPECT_DOUBLE_EQ(s.settle_max_time, 1.5);
  EXPECT_TRUE(s.settle_in_fluid);
  EXPECT_DOUBLE_EQ(s.tilt_time, 0.05);
  EXPECT_DOUBLE_EQ(*s.load_time, 0.03);
  EXPECT_DOUBLE_EQ(s.plate_mass, 0.8);
  EXPECT_DOUBLE_EQ(s.plate_damping_ratio, 0.7);

  EXPECT_DOUBLE_EQ(s.sample_interval, 0.004);
  EXPECT_EQ(s.samples_per_decade, 8);
  EXPECT_DOUBLE_EQ(s.core_margin, 1.5 * s.mean_diameter);
  EXPECT_EQ(s.histogram_times, (std::vector<double>{0.5, 1.5}));
  EXPECT_EQ(s.histogram_bins, 30);
  EXPECT_EQ(s.snapshot_times, (std::vector<double>{0.25}));
  EXPECT_DOUBLE_EQ(s.snapshot_interval, 0.1);
  EXPECT_TRUE(s.snapshot_stages);

  EXPECT_EQ(s.guards.check_interval, 50);
  EXPECT_DOUBLE_EQ(s.guards.max_overlap_ratio, 0.02);
  EXPECT_TRUE(s.guards.domain_check);
  ExpectVec(s.guards.domain_min, -5, -6, -7);
  ExpectVec(s.guards.domain_max, 5, 6, 7);
  EXPECT_DOUBLE_EQ(s.guards.energy_growth_fraction, 0.25);
  EXPECT_DOUBLE_EQ(s.guards.kinetic_energy_limit, 3.0);
}

// The proto documents the letter's baseline as its defaults; unset, every
// field must come out as core's default, and those are that baseline.
TEST(GyratoryFromProtoTest, UnsetFieldsTakeCoreDefaults) {
  const core::GyratorySpec s = FromProto(v1::GyratoryScene());
  const core::GyratorySpec d;
  EXPECT_EQ(s.mean_diameter, d.mean_diameter);
  EXPECT_EQ(s.size_spread, d.size_spread);
  EXPECT_EQ(s.material.name, d.material.name);
  EXPECT_EQ(s.material.youngs_modulus, d.material.youngs_modulus);
  EXPECT_EQ(s.material.poisson_ratio, d.material.poisson_ratio);
  EXPECT_EQ(s.material.density, d.material.density);
  EXPECT_EQ(s.material.friction, d.material.friction);
  EXPECT_EQ(s.material.restitution, d.material.restitution);
  EXPECT_EQ(s.wall_friction, d.wall_friction);
  EXPECT_EQ(s.particle_count, d.particle_count);
  EXPECT_EQ(s.fill_height, d.fill_height);
  EXPECT_EQ(s.mold_diameter, d.mold_diameter);
  EXPECT_EQ(s.tilt, d.tilt);
  EXPECT_EQ(s.gyration_speed, d.gyration_speed);
  EXPECT_EQ(s.pressure, d.pressure);
  EXPECT_EQ(s.lubrication.viscosity, d.lubrication.viscosity);
  EXPECT_EQ(s.lubrication.cutoff_max, d.lubrication.cutoff_max);
  EXPECT_EQ(s.lubrication.cutoff_min, d.lubrication.cutoff_min);
  EXPECT_EQ(s.lubrication.walls, d.lubrication.walls);
  EXPECT_EQ(s.lubrication.single_precision, d.lubrication.single_precision);
  EXPECT_EQ(s.rayleigh_fraction, d.rayleigh_fraction);
  EXPECT_EQ(s.time_step, d.time_step);
  EXPECT_EQ(s.stiffness_scale, d.stiffness_scale);
  EXPECT_EQ(s.skin, d.skin);
  EXPECT_EQ(s.seed, d.seed);
  EXPECT_EQ(s.threads, 1);
  EXPECT_EQ(s.duration, d.duration);
  EXPECT_EQ(s.gyrations, d.gyrations);
  EXPECT_EQ(s.target_solid_fraction, d.target_solid_fraction);
  EXPECT_EQ(s.settle_energy_ratio, d.settle_energy_ratio);
  EXPECT_EQ(s.settle_max_time, d.settle_max_time);
  EXPECT_EQ(s.settle_in_fluid, d.settle_in_fluid);
  EXPECT_EQ(s.tilt_time, d.tilt_time);
  EXPECT_EQ(s.load_time, d.load_time);
  EXPECT_EQ(s.plate_mass, d.plate_mass);
  EXPECT_EQ(s.plate_damping_ratio, d.plate_damping_ratio);
  EXPECT_EQ(s.sample_interval, d.sample_interval);
  EXPECT_TRUE(s.histogram_times.empty());
  EXPECT_EQ(s.histogram_bins, d.histogram_bins);
  EXPECT_EQ(s.guards.check_interval, d.guards.check_interval);
  EXPECT_EQ(s.guards.max_overlap_ratio, d.guards.max_overlap_ratio);
  EXPECT_EQ(s.guards.energy_growth_fraction, d.guards.energy_growth_fraction);
  EXPECT_EQ(s.guards.kinetic_energy_limit, d.guards.kinetic_energy_limit);

  // ... and the documented defaults, in the message's units.
  EXPECT_DOUBLE_EQ(s.mean_diameter, 2e-3);                     // 2 mm
  EXPECT_DOUBLE_EQ(s.tilt, 0.25 * std::numbers::pi / 180.0);   // 0.25 deg
  EXPECT_DOUBLE_EQ(s.gyration_speed, 30.0 / 60.0);             // 30 rpm
  EXPECT_DOUBLE_EQ(s.pressure, 100e3);                         // 100 kPa
  EXPECT_DOUBLE_EQ(s.lubrication.viscosity, 100e-3);           // 100 cP
  EXPECT_DOUBLE_EQ(core::GyratoryMoldDiameter(s), 20 * 2e-3);  // D = 20 d
}

TEST(GyratoryFromProtoTest, ExplicitZeroIsKept) {
  v1::GyratoryScene g;
  g.set_viscosity_cp(0.0);  // dry: the documented way to switch the fluid off
  g.set_tilt_deg(0.0);
  g.set_pressure_kpa(0.0);
  g.set_stiffness_scale(0.0);
  g.set_particle_count(0);
  g.set_seed(0);
  const core::GyratorySpec s = FromProto(g);
  EXPECT_EQ(s.lubrication.viscosity, 0.0);
  EXPECT_FALSE(s.lubrication.enabled());
  EXPECT_EQ(s.tilt, 0.0);
  EXPECT_EQ(s.pressure, 0.0);
  EXPECT_EQ(s.stiffness_scale, 0.0);
  EXPECT_EQ(s.particle_count, 0);
  EXPECT_EQ(s.seed, 0u);
}

// Core checks the cut-offs as a pair once either is non-zero, so one set
// alone must not leave the other at 0 ("> 0" would fail for a field the
// user never wrote).
TEST(GyratoryFromProtoTest, OneCutoffSetGivesTheOtherItsDefault) {
  v1::GyratoryScene g;
  g.set_duration(0.1);
  g.set_mean_diameter_mm(4.0);
  g.set_lubrication_cutoff_max_d(0.5);
  core::GyratorySpec s = FromProto(g);
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_max, 2e-3);
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_min, 4e-4);  // 0.1 d
  EXPECT_TRUE(ValidateGyratoryScene(g).empty()) << core::FormatViolations(ValidateGyratoryScene(g));

  g.clear_lubrication_cutoff_max_d();
  g.set_lubrication_cutoff_min_d(0.05);
  s = FromProto(g);
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_max, 4e-3);  // d
  EXPECT_DOUBLE_EQ(s.lubrication.cutoff_min, 2e-4);
}

// Resolves a violation's field path ("gyratory.guards.check_interval",
// "gyratory.histogram_times[1]") against the message, so a test can say that
// every reported name is a field of the JSON.
bool IsFieldPath(const std::string& path, const google::protobuf::Descriptor* descriptor) {
  std::size_t start = 0;
  while (descriptor != nullptr) {
    const std::size_t dot = path.find('.', start);
    std::string name =
        path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (const std::size_t bracket = name.find('['); bracket != std::string::npos) {
      name.resize(bracket);
    }
    const FieldDescriptor* field = descriptor->FindFieldByName(name);
    if (field == nullptr) return false;
    if (dot == std::string::npos) return true;
    descriptor = field->message_type();
    start = dot + 1;
  }
  return false;
}

using ::testing::HasSubstr;

std::string FindViolation(const std::vector<core::Violation>& violations,
                          const std::string& field) {
  for (const core::Violation& v : violations) {
    if (v.field == field) return v.ToString();
  }
  return "";
}

TEST(ValidateGyratorySceneTest, NamesEveryFieldAsTheJsonDoesInItsUnits) {
  // Every non-SI field out of range, and a few SI ones.
  v1::GyratoryScene g;
  g.set_mean_diameter_mm(500.0);  // core: <= 0.1 m
  g.set_fill_height_mm(-1.0);
  g.set_tilt_deg(20.0);     // core: <= 10 deg, in rad
  g.set_speed_rpm(0.0);     // core: > 1e-3 rev/s
  g.set_pressure_kpa(0.0);  // core: >= 1 Pa
  g.set_viscosity_cp(2e6);  // core: <= 1000 Pa s
  g.set_lubrication_cutoff_max_d(0.05);
  g.set_lubrication_cutoff_min_d(0.2);
  g.set_stiffness_scale(0.0);
  g.mutable_material()->set_restitution(2.0);
  g.mutable_material()->set_rolling_friction(-0.1);
  g.add_histogram_times(-1.0);
  g.mutable_guards()->set_check_interval(0);
  const std::vector<core::Violation> violations = ValidateGyratoryScene(g);

  for (const core::Violation& v : violations) {
    ASSERT_EQ(v.field.rfind("gyratory.", 0), 0u) << v.ToString();
    EXPECT_TRUE(IsFieldPath(v.field.substr(9), v1::GyratoryScene::descriptor()))
        << "not a field of the JSON: " << v.ToString();
  }
  // Values and ranges in the message's units.
  EXPECT_THAT(FindViolation(violations, "gyratory.mean_diameter_mm"),
              HasSubstr("= 500: allowed >= 0.01 and <= 100 mm"));
  EXPECT_THAT(FindViolation(violations, "gyratory.fill_height_mm"), HasSubstr("= -1: "));
  EXPECT_THAT(FindViolation(violations, "gyratory.tilt_deg"),
              HasSubstr("= 20: allowed >= 0 and <= 10 deg"));
  EXPECT_THAT(FindViolation(violations, "gyratory.speed_rpm"), HasSubstr("= 0: allowed > 0.06"));
  EXPECT_THAT(FindViolation(violations, "gyratory.speed_rpm"), HasSubstr("rpm"));
  EXPECT_THAT(FindViolation(violations, "gyratory.pressure_kpa"),
              HasSubstr("= 0: allowed >= 0.001 and <= 1e+06 kPa"));
  EXPECT_THAT(FindViolation(violations, "gyratory.viscosity_cp"),
              HasSubstr("= 2e+06: allowed >= 0 and <= 1e+06 cP"));
  EXPECT_THAT(FindViolation(violations, "gyratory.lubrication_cutoff_max_d"),
              HasSubstr("= 0.05: allowed > "));
  EXPECT_THAT(FindViolation(violations, "gyratory.lubrication_cutoff_max_d"), HasSubstr("0.2"));
  EXPECT_THAT(FindViolation(violations, "gyratory.stiffness_scale"), HasSubstr("= 0: "));
  EXPECT_THAT(FindViolation(violations, "gyratory.material.restitution"), HasSubstr("= 2: "));
  EXPECT_THAT(FindViolation(violations, "gyratory.material.rolling_friction"),
              HasSubstr("= -0.1: allowed >= 0 and <= 1"));
  EXPECT_THAT(FindViolation(violations, "gyratory.histogram_times[0]"), HasSubstr("= -1: "));
  EXPECT_THAT(FindViolation(violations, "gyratory.guards.check_interval"), HasSubstr("= 0: "));
  // No stop criterion set either.
  EXPECT_THAT(FindViolation(violations, "gyratory.duration"), HasSubstr("= 0: "));
  EXPECT_EQ(violations.size(), 13u) << core::FormatViolations(violations);
}

TEST(ValidateGyratorySceneTest, AMinimalSceneIsValid) {
  v1::GyratoryScene g;
  g.set_duration(0.1);
  const std::vector<core::Violation> violations = ValidateGyratoryScene(g);
  EXPECT_TRUE(violations.empty()) << core::FormatViolations(violations);
}

// A result (and analysis) with every field set to something non-zero.
core::GyratoryResult SomeGyratoryResult() {
  core::GyratoryResult r;
  r.samples.push_back({0.0, 0.0, 0.0, 0.0, 0.03, 0.58, 1e5, 2e3, 4.5, 1e-6, 0.004, 0.6});
  r.samples.push_back({0.02, 2.8, 3.1, 0.01, 0.0299, 0.581, 1.01e5, 1.5e3, 4.6, 2e-6, 0.005, 0.605});
  r.gyrations.push_back({0, 0.0, 0.03, 0.58, 42.0});
  r.gyrations.push_back({1, 2.0, 0.029, 0.6, 40.0});
  r.stages.push_back({"settle", 0.4, 0.57, 1e-9, 3.5, "kinetic energy below 1e-06 N m g d"});
  core::ForceHistogram h;
  h.time = 0.02;
  h.mean_force = 0.8;
  h.contacts = 900;
  h.edges = {1e-3, 1.0, 10.0};
  h.density = {0.2, 0.05};
  h.counts = {600, 300};
  r.histograms.push_back(h);
  r.time_scales = {0.0137, 73.0, 1e-6, 4e-4, 1.4e-8, 5.5e-3};
  r.stop_reason = "duration";
  r.particle_count = 300;
  r.mold_diameter = 0.04;
  r.youngs_modulus = 3e8;
  r.fines_volume_fraction = 0.39;  // as a gradation's (gradation_conversion_test.cc)
  r.statistics.steps = 1000;
  r.statistics.particles = 300;
  r.statistics.simulated_time = 0.5;
  r.statistics.wall_seconds = 2.0;
  r.statistics.ns_per_particle_step = 300.0;
  r.statistics.neighbor_builds = 7;
  r.statistics.time_step = {1e-6, 2e-6, 3e-6, 4e-6, 1e-6, "rayleigh"};
  return r;
}

core::analysis::CompactionAnalysis SomeAnalysis() {
  using core::analysis::CompactionLaw;
  core::analysis::CompactionAnalysis a;
  a.elastic = {2e-6, 2e-3, 1.5e-3, {1.49e-3, 2e-5, 2'000'000}};
  a.visco_plastic = {0.5785, 0.5795};
  a.fit_start = 0.01;
  core::analysis::FitResult f;
  f.law = CompactionLaw::kKnight;
  f.converged = false;
  f.message = "did not converge in 200 iterations";
  f.parameters = {{"phi_f", 0.62, 0.01, 0.5, 0.74},
                  {"tau", 0.1, std::numeric_limits<double>::infinity(), 1e-6, 1e3}};
  f.rmse = 1e-4;
  f.r_squared = 0.99;
  f.aic = -300.0;
  f.points = 40;
  f.t_min = 0.01;
  f.t_max = 0.5;
  f.identifiable = true;
  f.max_correlation = 0.9;
  f.most_correlated = "phi_f,tau";
  a.fits.fits = {f};
  a.fits.best = "knight";
  a.per_gyration = f;
  a.per_gyration.law = CompactionLaw::kLogLinear;
  a.per_gyration.t_min = 1.0;
  a.per_gyration.t_max = 20.0;
  a.creep = {1.1e-3, 1.5e-4, 0.8, 0.015, 0.5, 30};
  a.core_creep = {3e-4, 1e-4, 0.7, 0.015, 0.5, 30};
  return a;
}

TEST(GyratoryToProtoTest, EveryMessageFieldIsFilled) {
  core::GyratoryResult result = SomeGyratoryResult();
  // A failure too (with the analysis passed anyway), so that every field of
  // the message, failure included, must be filled: a field added to the
  // proto fails here until ToProto fills it.
  result.failure = core::GuardTrip{"overlap", 200, 2e-5, 0.3, 0.05, 1, "too much overlap"};
  // Row 0 holds the zeros of t = 0, which a presence check cannot tell from unset.
  result.samples.erase(result.samples.begin());
  result.gyrations.erase(result.gyrations.begin());
  core::analysis::CompactionAnalysis analysis = SomeAnalysis();
  analysis.visco_plastic.erase(analysis.visco_plastic.begin());
  analysis.fits.fits[0].converged = true;
  analysis.per_gyration.converged = true;
  ExpectEveryFieldSet(ToProto(result, &analysis), "gyratory_result");
}

TEST(GyratoryToProtoTest, EveryValueReachesTheMessage) {
  const core::analysis::CompactionAnalysis analysis = SomeAnalysis();
  const v1::GyratoryResult r = ToProto(SomeGyratoryResult(), &analysis);
  EXPECT_EQ(r.status(), v1::GyratoryResult::SUCCEEDED);
  EXPECT_FALSE(r.has_failure());
  EXPECT_EQ(r.stop_reason(), "duration");

  ASSERT_EQ(r.samples_size(), 2);
  const v1::CompactionSample& s = r.samples(1);
  EXPECT_EQ(s.t(), 0.02);
  EXPECT_EQ(s.t_hat(), 2.8);
  EXPECT_EQ(s.t_tilde(), 3.1);
  EXPECT_EQ(s.gyrations(), 0.01);
  EXPECT_EQ(s.height(), 0.0299);
  EXPECT_EQ(s.solid_fraction(), 0.581);
  ASSERT_TRUE(s.has_visco_plastic_solid_fraction());
  EXPECT_EQ(s.visco_plastic_solid_fraction(), 0.5795);
  EXPECT_EQ(s.pressure(), 1.01e5);
  EXPECT_EQ(s.pressure_rms(), 1.5e3);
  EXPECT_EQ(s.coordination(), 4.6);
  EXPECT_EQ(s.kinetic_energy(), 2e-6);
  EXPECT_EQ(s.max_overlap_ratio(), 0.005);
  ASSERT_TRUE(s.has_core_solid_fraction());
  EXPECT_EQ(s.core_solid_fraction(), 0.605);

  ASSERT_EQ(r.gyrations_size(), 2);
  EXPECT_EQ(r.gyrations(1).gyration(), 1);
  EXPECT_EQ(r.gyrations(1).t(), 2.0);
  EXPECT_EQ(r.gyrations(1).height(), 0.029);
  EXPECT_EQ(r.gyrations(1).solid_fraction(), 0.6);
  EXPECT_EQ(r.gyrations(1).air_voids_percent(), 40.0);

  ASSERT_EQ(r.stages_size(), 1);
  EXPECT_EQ(r.stages(0).name(), "settle");
  EXPECT_EQ(r.stages(0).end_time(), 0.4);
  EXPECT_EQ(r.stages(0).solid_fraction(), 0.57);
  EXPECT_EQ(r.stages(0).kinetic_energy(), 1e-9);
  EXPECT_EQ(r.stages(0).wall_seconds(), 3.5);
  EXPECT_EQ(r.stages(0).note(), "kinetic energy below 1e-06 N m g d");

  ASSERT_EQ(r.histograms_size(), 1);
  const v1::ForceHistogram& h = r.histograms(0);
  EXPECT_EQ(h.t(), 0.02);
  EXPECT_EQ(h.mean_force(), 0.8);
  EXPECT_EQ(h.contacts(), 900);
  EXPECT_THAT(h.edges(), ::testing::ElementsAre(1e-3, 1.0, 10.0));
  EXPECT_THAT(h.density(), ::testing::ElementsAre(0.2, 0.05));
  EXPECT_THAT(h.counts(), ::testing::ElementsAre(600, 300));

  const v1::TimeScales& ts = r.time_scales();
  EXPECT_EQ(ts.shear_rate(), 0.0137);
  EXPECT_EQ(ts.shear_time(), 73.0);
  EXPECT_EQ(ts.viscous_time(), 1e-6);
  EXPECT_EQ(ts.inertial_time(), 4e-4);
  EXPECT_EQ(ts.viscous_number(), 1.4e-8);
  EXPECT_EQ(ts.inertial_number(), 5.5e-3);

  const v1::ElasticCorrection& e = r.elastic();
  EXPECT_EQ(e.overlap(), 2e-6);
  EXPECT_EQ(e.overlap_ratio(), 2e-3);
  EXPECT_EQ(e.delta_phi(), 1.5e-3);
  EXPECT_EQ(e.monte_carlo_delta_phi(), 1.49e-3);
  EXPECT_EQ(e.monte_carlo_standard_error(), 2e-5);
  EXPECT_EQ(e.monte_carlo_samples(), 2'000'000);

  const v1::CompactionFits& fits = r.fits();
  EXPECT_EQ(fits.best(), "knight");
  EXPECT_EQ(fits.fit_start(), 0.01);
  ASSERT_EQ(fits.laws_size(), 1);
  const v1::CompactionFit& f = fits.laws(0);
  EXPECT_EQ(f.law(), "knight");
  EXPECT_FALSE(f.converged());
  EXPECT_EQ(f.message(), "did not converge in 200 iterations");
  ASSERT_EQ(f.parameters_size(), 2);
  EXPECT_EQ(f.parameters(0).name(), "phi_f");
  EXPECT_EQ(f.parameters(0).value(), 0.62);
  EXPECT_EQ(f.parameters(0).standard_error(), 0.01);
  EXPECT_EQ(f.parameters(0).lower(), 0.5);
  EXPECT_EQ(f.parameters(0).upper(), 0.74);
  EXPECT_TRUE(std::isinf(f.parameters(1).standard_error()));
  EXPECT_EQ(f.rmse(), 1e-4);
  EXPECT_EQ(f.r_squared(), 0.99);
  EXPECT_EQ(f.aic(), -300.0);
  EXPECT_EQ(f.points(), 40);
  EXPECT_EQ(f.window_start(), 0.01);
  EXPECT_EQ(f.window_end(), 0.5);
  EXPECT_EQ(fits.per_gyration().law(), "log_linear");
  EXPECT_EQ(fits.per_gyration().window_start(), 1.0);
  EXPECT_EQ(fits.per_gyration().window_end(), 20.0);
  EXPECT_TRUE(f.identifiable());
  EXPECT_EQ(f.max_correlation(), 0.9);
  EXPECT_EQ(f.most_correlated(), "phi_f,tau");
  EXPECT_EQ(fits.creep().slope(), 1.1e-3);
  EXPECT_EQ(fits.creep().standard_error(), 1.5e-4);
  EXPECT_EQ(fits.creep().residual_autocorrelation(), 0.8);
  EXPECT_EQ(fits.creep().window_start(), 0.015);
  EXPECT_EQ(fits.creep().window_end(), 0.5);
  EXPECT_EQ(fits.creep().points(), 30);
  EXPECT_EQ(fits.core_creep().slope(), 3e-4);

  EXPECT_EQ(r.particle_count(), 300);
  EXPECT_EQ(r.mold_diameter(), 0.04);
  EXPECT_EQ(r.youngs_modulus(), 3e8);
  EXPECT_EQ(r.statistics().steps(), 1000);
  EXPECT_EQ(r.statistics().particles(), 300);
  EXPECT_EQ(r.statistics().simulated_time(), 0.5);
  EXPECT_EQ(r.statistics().wall_seconds(), 2.0);
  EXPECT_EQ(r.statistics().ns_per_particle_step(), 300.0);
  EXPECT_EQ(r.statistics().neighbor_builds(), 7u);
  EXPECT_EQ(r.statistics().time_step().time_step(), 1e-6);
  EXPECT_EQ(r.statistics().time_step().lubrication(), 4e-6);
  EXPECT_EQ(r.statistics().time_step().binding(), "rayleigh");
}

TEST(GyratoryToProtoTest, WithoutAnAnalysisTheAnalysedFieldsStayUnset) {
  core::GyratoryResult result = SomeGyratoryResult();
  result.stop_reason.clear();
  result.failure = core::GuardTrip{"particle_lost", 400, 0.1, 0.021, 0.02, 7, "left the mold"};
  const v1::GyratoryResult r = ToProto(result, nullptr);
  EXPECT_EQ(r.status(), v1::GyratoryResult::FAILED);
  ASSERT_TRUE(r.has_failure());
  EXPECT_EQ(r.failure().guard(), "particle_lost");
  EXPECT_EQ(r.failure().particle(), 7);
  EXPECT_FALSE(r.has_elastic());
  EXPECT_FALSE(r.has_fits());
  ASSERT_EQ(r.samples_size(), 2);
  EXPECT_FALSE(r.samples(0).has_visco_plastic_solid_fraction());
  EXPECT_EQ(r.samples(1).solid_fraction(), 0.581);  // the partial curve is kept
}

TEST(GyratoryToProtoTest, ACancelledRunSaysSo) {
  core::GyratoryResult result = SomeGyratoryResult();
  result.stop_reason = "cancelled";
  EXPECT_EQ(ToProto(result, nullptr).status(), v1::GyratoryResult::CANCELLED);
}

}  // namespace
}  // namespace gyrocomp::server
