#include "integrate/integrator.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GYROCOMP_INTEGRATOR_AVX2 1
#include <immintrin.h>
#else
#define GYROCOMP_INTEGRATOR_AVX2 0
#endif

namespace gyrocomp::core {
namespace {

// out[i] = a[i] + b[i] * (half * inv[i]) for [begin, end), as Vec3
// arithmetic does it (out may be a).
void KickScalar(Vec3* out, const Vec3* a, const Vec3* b, const double* inv, double half,
                std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) out[i] = a[i] + b[i] * (half * inv[i]);
}

void ResetScalar(Particles& p, const Vec3& gravity, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    p.force[i] = gravity * p.Mass(i);
    p.torque[i] = Vec3{};
  }
}

#if GYROCOMP_INTEGRATOR_AVX2
static_assert(sizeof(Vec3) == 3 * sizeof(double));

// The same four spheres at a time: their twelve components as three
// vectors, each multiplied by its sphere's factor (the same operations per
// component, so the same bits).
[[gnu::target("avx2")]] void KickAvx2(Vec3* out, const Vec3* a, const Vec3* b, const double* inv,
                                      double half, std::size_t begin, std::size_t end) {
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) {
    const __m256d s = _mm256_mul_pd(_mm256_set1_pd(half), _mm256_loadu_pd(inv + i));
    const __m256d s0 = _mm256_permute4x64_pd(s, 0x40);  // s0 s0 s0 s1
    const __m256d s1 = _mm256_permute4x64_pd(s, 0xA5);  // s1 s1 s2 s2
    const __m256d s2 = _mm256_permute4x64_pd(s, 0xFE);  // s2 s3 s3 s3
    double* o = &out[i].x;
    const double* x = &a[i].x;
    const double* y = &b[i].x;
    _mm256_storeu_pd(o, _mm256_add_pd(_mm256_loadu_pd(x), _mm256_mul_pd(_mm256_loadu_pd(y), s0)));
    _mm256_storeu_pd(
        o + 4, _mm256_add_pd(_mm256_loadu_pd(x + 4), _mm256_mul_pd(_mm256_loadu_pd(y + 4), s1)));
    _mm256_storeu_pd(
        o + 8, _mm256_add_pd(_mm256_loadu_pd(x + 8), _mm256_mul_pd(_mm256_loadu_pd(y + 8), s2)));
  }
  KickScalar(out, a, b, inv, half, i, end);
}

// force = g (1 / inv_mass), torque = 0, four spheres at a time.
[[gnu::target("avx2")]] void ResetAvx2(Particles& p, const Vec3& g, std::size_t begin,
                                       std::size_t end) {
  Vec3* force = p.force.data();
  Vec3* torque = p.torque.data();
  const double* inv_mass = p.inv_mass.data();
  const __m256d g0 = _mm256_setr_pd(g.x, g.y, g.z, g.x);
  const __m256d g1 = _mm256_setr_pd(g.y, g.z, g.x, g.y);
  const __m256d g2 = _mm256_setr_pd(g.z, g.x, g.y, g.z);
  const __m256d zero = _mm256_setzero_pd();
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) {
    const __m256d m = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_loadu_pd(inv_mass + i));
    double* f = &force[i].x;
    _mm256_storeu_pd(f, _mm256_mul_pd(g0, _mm256_permute4x64_pd(m, 0x40)));
    _mm256_storeu_pd(f + 4, _mm256_mul_pd(g1, _mm256_permute4x64_pd(m, 0xA5)));
    _mm256_storeu_pd(f + 8, _mm256_mul_pd(g2, _mm256_permute4x64_pd(m, 0xFE)));
    double* t = &torque[i].x;
    _mm256_storeu_pd(t, zero);
    _mm256_storeu_pd(t + 4, zero);
    _mm256_storeu_pd(t + 8, zero);
  }
  ResetScalar(p, g, i, end);
}

const bool kAvx2 = __builtin_cpu_supports("avx2");
#endif

void Kick(Vec3* out, const Vec3* a, const Vec3* b, const double* inv, double half,
          std::size_t begin, std::size_t end) {
#if GYROCOMP_INTEGRATOR_AVX2
  if (kAvx2) {
    KickAvx2(out, a, b, inv, half, begin, end);
    return;
  }
#endif
  KickScalar(out, a, b, inv, half, begin, end);
}

}  // namespace

void HalfKick(Particles& p, double dt, bool rotation, std::size_t begin, std::size_t end) {
  const double half = 0.5 * dt;
  Kick(p.velocity.data(), p.velocity.data(), p.force.data(), p.inv_mass.data(), half, begin, end);
  if (!rotation) return;
  Kick(p.angular_velocity.data(), p.angular_velocity.data(), p.torque.data(), p.inv_inertia.data(),
       half, begin, end);
}

void PredictVelocities(const Particles& p, double dt, bool rotation, Vec3* velocity,
                       Vec3* angular_velocity, std::size_t begin, std::size_t end) {
  const double half = 0.5 * dt;
  Kick(velocity, p.velocity.data(), p.force.data(), p.inv_mass.data(), half, begin, end);
  if (rotation) {
    Kick(angular_velocity, p.angular_velocity.data(), p.torque.data(), p.inv_inertia.data(), half,
         begin, end);
  } else {
    for (std::size_t i = begin; i < end; ++i) angular_velocity[i] = p.angular_velocity[i];
  }
}

void ResetForces(Particles& p, const Vec3& gravity, std::size_t begin, std::size_t end) {
#if GYROCOMP_INTEGRATOR_AVX2
  if (kAvx2) {
    ResetAvx2(p, gravity, begin, end);
    return;
  }
#endif
  ResetScalar(p, gravity, begin, end);
}

void Drift(Particles& p, double dt, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) p.position[i] += p.velocity[i] * dt;
}

}  // namespace gyrocomp::core
