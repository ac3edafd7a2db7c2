// Structure-of-arrays particle storage. Index i runs over local particles
// [0, local_count()) followed by ghost copies (none yet: the layout is kept
// ready for a domain split across MPI ranks, as LAMMPS does). Each particle
// has a stable id (its index in the spec) that survives reordering.
#pragma once

#include <cstdint>
#include <vector>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

class Particles {
 public:
  // Appends a sphere at rest-frame state; returns its index.
  std::size_t Add(std::int64_t id, double radius, double density, int material,
                  const Vec3& position, const Vec3& velocity = {},
                  const Vec3& angular_velocity = {});

  std::size_t size() const { return radius.size(); }
  // n particles, every array resized (new entries zero): for a caller that
  // fills them itself (a split scene's ranks, domain.h).
  void Resize(std::size_t n);
  std::size_t local_count() const { return local_count_; }

  // new[i] = old[order[i]] for every per-particle array. Callers that keep
  // per-particle data of their own permute it with the same order.
  void Reorder(const std::vector<std::size_t>& order);

  double Mass(std::size_t i) const { return 1.0 / inv_mass[i]; }
  double Volume(std::size_t i) const;

  std::vector<std::int64_t> id;
  std::vector<int> material;
  std::vector<double> radius;
  std::vector<double> inv_mass;
  std::vector<double> inv_inertia;
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> force;
  std::vector<Vec3> torque;

 private:
  std::size_t local_count_ = 0;
};

// Applies new[i] = old[order[i]] to one array.
template <typename T>
void ApplyOrder(std::vector<T>& values, const std::vector<std::size_t>& order) {
  std::vector<T> out;
  out.reserve(values.size());
  for (std::size_t k : order) out.push_back(values[k]);
  values.swap(out);
}

}  // namespace gyrocomp::core
