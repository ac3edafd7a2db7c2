// FromProto / ToProto: every proto field reaches core (and back), and an
// unset field takes core's default.
#include "spec_conversion.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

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

  v1::Cylinder* c = s.add_cylinders();
  Set(c->mutable_center(), 1.1, 1.2, 1.3);
  Set(c->mutable_axis(), 1, 0, 0);
  c->set_radius(0.05);
  Set(c->mutable_angular_velocity(), 0, 0, 3.14);
  c->set_material(4);
  c->set_friction(0.45);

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
  v1::Output* o = s.mutable_output();
  o->add_trajectory_particles(0);
  o->add_trajectory_particles(7);
  o->set_trajectory_interval(1e-3);
  o->set_final_state(true);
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

  ASSERT_EQ(s.cylinders.size(), 1u);
  const core::CylinderSpec& c = s.cylinders[0];
  ExpectVec(c.center, 1.1, 1.2, 1.3);
  ExpectVec(c.axis, 1, 0, 0);
  EXPECT_DOUBLE_EQ(c.radius, 0.05);
  ExpectVec(c.angular_velocity, 0, 0, 3.14);
  EXPECT_EQ(c.material, 4);
  EXPECT_DOUBLE_EQ(c.friction, 0.45);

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
  EXPECT_EQ(s.output.trajectory_particles, (std::vector<std::int64_t>{0, 7}));
  EXPECT_DOUBLE_EQ(s.output.trajectory_interval, 1e-3);
  EXPECT_TRUE(s.output.final_state);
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

}  // namespace
}  // namespace gyrocomp::server
