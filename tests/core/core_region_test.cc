// The core region's sphere volumes against closed forms: spherical caps cut
// by the plates, a sphere bored through by the cylinder, and a Monte Carlo
// estimate where the cylinder and a plate cut the same sphere.
#include "gyrocomp/core/core_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "gyrocomp/core/gyratory_scene.h"

namespace gyrocomp::core {
namespace {

constexpr double kPi = std::numbers::pi;

double SphereVolume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }
// A cap of height h of a sphere of radius r.
double CapVolume(double r, double h) { return kPi * h * h * (3.0 * r - h) / 3.0; }

CoreRegion Upright(double radius, double z_low, double z_high) {
  CoreRegion c;
  c.axis_point = {0, 0, 0};
  c.radius = radius;
  c.z_low = z_low;
  c.z_high = z_high;
  return c;
}

TEST(CoreRegion, SpheresWhollyInsideOrOutsideCountWholeOrNothing) {
  const CoreRegion c = Upright(10.0, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(SphereVolumeInRegion({1, 2, 5}, 1.0, c), SphereVolume(1.0));
  EXPECT_EQ(SphereVolumeInRegion({0, 0, 12}, 1.0, c), 0.0);
  EXPECT_EQ(SphereVolumeInRegion({12, 0, 5}, 1.0, c), 0.0);
  EXPECT_EQ(SphereVolumeInRegion({0, 0, 5}, 1.0, Upright(0.0, 0.0, 10.0)), 0.0);
}

TEST(CoreRegion, APlateCutsASphericalCap) {
  const CoreRegion c = Upright(10.0, 0.0, 10.0);
  for (double depth : {0.1, 0.5, 1.0, 1.7}) {
    // Centre `depth` - r above the lower plane: the part above it is a cap of height depth.
    const double r = 1.0;
    EXPECT_NEAR(SphereVolumeInRegion({0, 0, depth - r}, r, c), CapVolume(r, depth), 1e-12)
        << depth;
    EXPECT_NEAR(SphereVolumeInRegion({0, 0, 10.0 - depth + r}, r, c), CapVolume(r, depth), 1e-12)
        << depth;
  }
}

TEST(CoreRegion, ACylinderThroughASphereLeavesTheBore) {
  // A sphere of radius R on the axis of a cylinder of radius a < R: the part
  // inside is the sphere minus a ring of volume (4 pi / 3) (R^2 - a^2)^(3/2).
  const double big = 1.0;
  for (double a : {0.2, 0.5, 0.9}) {
    const CoreRegion c = Upright(a, -5.0, 5.0);
    const double exact = SphereVolume(big) - 4.0 / 3.0 * kPi * std::pow(big * big - a * a, 1.5);
    EXPECT_NEAR(SphereVolumeInRegion({0, 0, 0}, big, c), exact, 1e-6 * SphereVolume(big)) << a;
  }
}

TEST(CoreRegion, CylinderAndPlateTogetherMatchMonteCarlo) {
  // A tilted region and a sphere cut by the mantle and the lower plane.
  CoreRegion c;
  c.axis_point = {0, 0, 0};
  const double tilt = 5.0 * kDegree;  // larger than any gyratory tilt, to test the drift
  c.axis = {std::sin(tilt), 0, std::cos(tilt)};
  c.radius = 4.0;
  c.z_low = -1.0;
  c.z_high = 20.0;
  const Vec3 center{4.2, 0.3, -0.6};
  const double r = 1.0;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  long inside = 0, total = 0;
  for (int k = 0; k < 4000000; ++k) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    if (Dot(p, p) > 1.0) continue;
    ++total;
    const Vec3 q = center + p * r;
    const Vec3 rel = q - c.axis_point;
    const Vec3 radial = rel - c.axis * Dot(rel, c.axis);
    if (q.z >= c.z_low && q.z <= c.z_high && Norm(radial) <= c.radius) ++inside;
  }
  const double fraction = static_cast<double>(inside) / static_cast<double>(total);
  const double standard_error = std::sqrt(fraction * (1.0 - fraction) / static_cast<double>(total));
  const double computed = SphereVolumeInRegion(center, r, c) / SphereVolume(r);
  EXPECT_NEAR(computed, fraction, 4.0 * standard_error);
  EXPECT_GT(fraction, 0.05);
  EXPECT_LT(fraction, 0.5);
}

TEST(CoreRegion, TheVolumeOfATiltedRegionIsItsEllipticSectionTimesItsHeight) {
  CoreRegion c = Upright(2.0, 1.0, 4.0);
  EXPECT_DOUBLE_EQ(c.Volume(), kPi * 4.0 * 3.0);
  const double tilt = 0.25 * kDegree;
  c.axis = {0, std::sin(tilt), std::cos(tilt)};
  EXPECT_DOUBLE_EQ(c.Volume(), kPi * 4.0 * 3.0 / std::cos(tilt));
  EXPECT_EQ(Upright(2.0, 4.0, 1.0).Volume(), 0.0);
}

TEST(CoreRegion, DiskIntersectionAreas) {
  EXPECT_DOUBLE_EQ(DiskIntersectionArea(1.0, 2.0, 0.5), kPi);
  EXPECT_EQ(DiskIntersectionArea(1.0, 2.0, 3.0), 0.0);
  // Two unit disks whose centres are 1 apart: 2 pi / 3 - sqrt(3) / 2.
  EXPECT_NEAR(DiskIntersectionArea(1.0, 1.0, 1.0), 2.0 * kPi / 3.0 - std::sqrt(3.0) / 2.0, 1e-14);
}

TEST(CoreRegion, ALatticeFillsTheCoreAtItsOwnSolidFraction) {
  // A simple cubic lattice (phi = pi / 6) much larger than the region: the
  // region's solid fraction is pi / 6 to within the boundary's sampling.
  std::vector<Vec3> centers;
  std::vector<double> radii;
  const double spacing = 1.0;
  for (int i = -12; i <= 12; ++i)
    for (int j = -12; j <= 12; ++j)
      for (int k = -2; k <= 22; ++k) {
        centers.push_back({i * spacing + 0.31, j * spacing + 0.17, k * spacing});
        radii.push_back(0.5);
      }
  const CoreRegion c = Upright(8.0, 2.3, 17.9);
  const double phi = SolidsVolumeInRegion(centers, radii, c) / c.Volume();
  EXPECT_NEAR(phi, kPi / 6.0, 0.01);
}

}  // namespace
}  // namespace gyrocomp::core
