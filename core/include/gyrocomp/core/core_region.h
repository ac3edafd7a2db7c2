// The core of a gyratory specimen: the part at least a margin away from the
// mold and from both plates (docs/physics.md section 5, wall layers). In a 10-20 d
// specimen the layers next to the walls are markedly looser than the bulk,
// so phi of the core is reported beside phi of the whole specimen.
#pragma once

#include <vector>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

// A cylinder of radius `radius` about the (tilted) mold axis through
// `axis_point`, cut by the horizontal planes z = z_low and z = z_high.
struct CoreRegion {
  Vec3 axis_point;       // a point on the mold axis, m
  Vec3 axis{0, 0, 1};    // unit vector along the mold axis (axis.z > 0)
  double radius = 0.0;   // m
  double z_low = 0.0;    // m
  double z_high = 0.0;   // m

  bool empty() const { return radius <= 0.0 || z_high <= z_low; }
  // pi r^2 (z_high - z_low) / cos(theta): the horizontal section of the
  // tilted cylinder is an ellipse.
  double Volume() const;
};

// The volume of one sphere inside the region, m^3. Spheres wholly inside or
// outside, or cut by the plates alone, are exact; a sphere that crosses the
// mantle is integrated over horizontal slices (Gauss-Legendre in the
// slice's polar angle, in panels between the kinks of the cut area), each
// slice a disk cut by the cylinder's elliptic section, taken near the
// sphere as the circle through the ellipse in the sphere's direction (its
// curvature differs by a part in 1e4 at 1.25 deg). Within 1e-6 of the
// sphere's volume in the tests.
double SphereVolumeInRegion(const Vec3& center, double radius, const CoreRegion& region);

// Sum of SphereVolumeInRegion over the spheres, m^3.
double SolidsVolumeInRegion(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                            const CoreRegion& region);

// The area of the intersection of two disks of radii a and b whose centres
// are `distance` apart, m^2.
double DiskIntersectionArea(double a, double b, double distance);

}  // namespace gyrocomp::core
