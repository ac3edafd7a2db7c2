// The walls as one system (wall_system.h): contact constants per wall and
// material, histories that follow the particles' order, loads summed in
// order, and the state written and read back.
#include "gyrocomp/core/wall_system.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace gyrocomp::core {
namespace {

double NoDamping(double) { return 0.0; }

WallSystem TwoWalls(std::size_t particles, std::size_t model_history = 0) {
  WallSystem walls;
  Wall floor = MakePlane({0, 0, 0}, {0, 0, 1}, 0, 0.3);
  floor.rigid = true;
  walls.Add(floor);
  walls.Add(MakeCylinder({0, 0, 0}, {0, 0, 1}, 0.01, 1, 0.0));
  const std::vector<Material> materials = {Material{"a", 1e8, 0.25, 2650.0, 0.3, 0.5},
                                           Material{"b", 3e8, 0.2, 2500.0, 0.1, 0.9}};
  walls.Initialize(materials, particles, model_history, NoDamping);
  return walls;
}

TEST(WallSystem, ConstantsPerWallAndMaterial) {
  const WallSystem walls = TwoWalls(3);
  const Material a{"a", 1e8, 0.25, 2650.0, 0.3, 0.5}, b{"b", 3e8, 0.2, 2500.0, 0.1, 0.9};
  // The rigid floor adds no compliance; the cylinder (material b) does.
  EXPECT_EQ(walls.Params(0, 0).effective_youngs, EffectiveYoungsModulusOnRigid(a));
  EXPECT_EQ(walls.Params(1, 1).effective_youngs, EffectiveYoungsModulus(b, b));
  EXPECT_EQ(walls.Params(0, 1).effective_shear, EffectiveShearModulus(a, b));
  // Each wall's own friction, whatever the material.
  EXPECT_EQ(walls.Params(1, 0).friction, 0.3);
  EXPECT_EQ(walls.Params(0, 1).friction, 0.0);
  EXPECT_TRUE(walls.any_friction());
  EXPECT_FALSE(walls.any_damping());
}

TEST(WallSystem, HistoriesFollowTheParticlesOrder) {
  WallSystem walls = TwoWalls(3, 1);
  for (std::size_t i = 0; i < 3; ++i) {
    walls.history(1)[i] = {double(i), 0, 0};
    walls.model_history(0, 0)[i] = {0, double(i), 0};
  }
  walls.ApplyOrder({2, 0, 1});
  EXPECT_EQ(walls.history(1)[0].x, 2.0);
  EXPECT_EQ(walls.history(1)[1].x, 0.0);
  EXPECT_EQ(walls.model_history(0, 0)[2].y, 1.0);
}

TEST(WallSystem, LoadsAreSummedOverThePassParts) {
  WallSystem walls = TwoWalls(1);
  std::vector<std::vector<WallLoad>> parts(2, std::vector<WallLoad>(2));
  parts[0][0] = {{0, 0, -1}, 1.0, 10.0, 1};
  parts[1][0] = {{0, 0, -2}, 2.0, 20.0, 2};
  parts[1][1] = {{1, 0, 0}, 0.5, 5.0, 1};
  walls.SumLoads(parts);
  EXPECT_EQ(walls.walls()[0].load.z, -3.0);
  EXPECT_EQ(walls.walls()[0].normal_load, 3.0);
  EXPECT_EQ(walls.walls()[0].contact_stiffness, 30.0);
  EXPECT_EQ(walls.walls()[0].contacts, 3);
  EXPECT_EQ(walls.walls()[1].contacts, 1);
}

TEST(WallSystem, TheStateReadsBackAndRefusesAnotherShape) {
  WallSystem walls = TwoWalls(2, 1);
  walls.walls()[0].velocity = {0, 0, 0.25};
  walls.walls()[0].servo_integral = 0.125;
  walls.history(0)[1] = {1, 2, 3};
  walls.model_history(1, 0)[0] = {4, 5, 6};
  ByteWriter out;
  walls.SaveState(out);

  WallSystem back = TwoWalls(2, 1);
  ByteReader in(out.bytes());
  back.RestoreState(in, 2, true);
  EXPECT_EQ(back.walls()[0].velocity.z, 0.25);
  EXPECT_EQ(back.walls()[0].servo_integral, 0.125);
  EXPECT_TRUE(back.walls()[0].rigid);  // rigidity comes with the scene
  EXPECT_EQ(back.history(0)[1].y, 2.0);
  EXPECT_EQ(back.model_history(1, 0)[0].z, 6.0);

  WallSystem other = TwoWalls(3, 1);
  ByteReader again(out.bytes());
  EXPECT_THROW(other.RestoreState(again, 3, true), std::runtime_error);
}

}  // namespace
}  // namespace gyrocomp::core
