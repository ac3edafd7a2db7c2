// Random insertion: no overlaps, inside the region, reproducible per seed.
#include <gtest/gtest.h>

#include <cmath>

#include "gyrocomp/core/insertion.h"

namespace gyrocomp::core {
namespace {

void ExpectNoOverlap(const std::vector<InsertedSphere>& s) {
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j)
      ASSERT_GE(Norm(s[i].position - s[j].position), s[i].radius + s[j].radius) << i << " " << j;
}

TEST(Insertion, CylinderFillIsInsideAndOverlapFree) {
  InsertionRegion region;
  region.kind = InsertionRegion::Kind::kCylinder;
  region.base_center = {0.001, -0.002, 0.01};
  region.radius = 0.02;
  region.height = 0.06;
  Random rng(9);
  const InsertionResult r = InsertRandomSpheres(1500, 0.8e-3, 1.2e-3, region, rng);
  ASSERT_TRUE(r.complete) << r.message;
  ASSERT_EQ(r.spheres.size(), 1500u);
  ExpectNoOverlap(r.spheres);
  double rmin = 1, rmax = 0;
  for (const auto& s : r.spheres) {
    const double rho = std::hypot(s.position.x - 0.001, s.position.y + 0.002);
    EXPECT_LE(rho + s.radius, region.radius * (1 + 1e-12));
    EXPECT_GE(s.position.z - s.radius, 0.01 - 1e-12);
    EXPECT_LE(s.position.z + s.radius, 0.07 + 1e-12);
    rmin = std::min(rmin, s.radius);
    rmax = std::max(rmax, s.radius);
  }
  EXPECT_GE(rmin, 0.8e-3);
  EXPECT_LE(rmax, 1.2e-3);
  EXPECT_LT(rmin, 0.82e-3);  // the whole range is drawn
  EXPECT_GT(rmax, 1.18e-3);
}

TEST(Insertion, ReproducibleForASeed) {
  InsertionRegion region;
  region.min = {0, 0, 0};
  region.max = {0.02, 0.02, 0.02};
  Random a(5), b(5), c(6);
  const auto ra = InsertRandomSpheres(200, 1e-3, 1e-3, region, a);
  const auto rb = InsertRandomSpheres(200, 1e-3, 1e-3, region, b);
  const auto rc = InsertRandomSpheres(200, 1e-3, 1e-3, region, c);
  for (std::size_t k = 0; k < 200; ++k) EXPECT_EQ(ra.spheres[k].position, rb.spheres[k].position);
  EXPECT_FALSE(ra.spheres[0].position == rc.spheres[0].position);
}

TEST(Insertion, RespectsExistingSpheresAndReportsAFullRegion) {
  InsertionRegion region;
  region.min = {0, 0, 0};
  region.max = {0.005, 0.005, 0.005};
  Random rng(1);
  const std::vector<InsertedSphere> existing{{{0.0025, 0.0025, 0.0025}, 1.5e-3}};
  const auto r = InsertRandomSpheres(1000, 0.5e-3, 0.5e-3, region, rng, existing, 2000);
  EXPECT_FALSE(r.complete);
  EXPECT_NE(r.message.find("too small"), std::string::npos);
  auto all = r.spheres;
  all.push_back(existing[0]);
  ExpectNoOverlap(all);
}

TEST(Random, UniformIsInRangeAndWellSpread) {
  Random rng(123);
  double sum = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
  // The state round-trips (for checkpoints).
  Random copy(1);
  copy.set_state(rng.state());
  EXPECT_EQ(copy.NextU64(), rng.NextU64());
}

}  // namespace
}  // namespace gyrocomp::core
