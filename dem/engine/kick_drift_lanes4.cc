// Kicks and drift of particles in blocks of 4 on AVX2 lanes, compiled with
// -mavx2 (see dem/CMakeLists.txt) and called only where the processor has
// AVX2. Per component the operations are those of kick_one() and the drift
// in simulation.cc, in their order, so the results are the same bits.
#include "dem/engine/kick_drift.h"

#include <immintrin.h>

namespace
{
inline __m256d damped(__m256d f, __m256d v, __m256d alpha)
{
  // f - (v != 0 ? copysign(alpha |f|, v) : 0)
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d mag = _mm256_mul_pd(alpha, _mm256_andnot_pd(sign, f));
  const __m256d cs = _mm256_or_pd(mag, _mm256_and_pd(v, sign));
  const __m256d nonzero = _mm256_cmp_pd(v, _mm256_setzero_pd(), _CMP_NEQ_UQ);
  return _mm256_sub_pd(f, _mm256_and_pd(nonzero, cs));
}

/// One kick of 4 components: v + f' * h.
inline __m256d kick(__m256d v, __m256d f, __m256d h, __m256d alpha, bool damping)
{
  const __m256d fd = damping ? damped(f, v, alpha) : f;
  return _mm256_add_pd(v, _mm256_mul_pd(fd, h));
}

/// Kick(s) of 4 velocity components at @p o by their forces, then move
/// their positions: the translational and the rotational update alike.
inline void kick_and_move(double* vel, const double* force, double* pos, std::size_t o,
                          __m256d h, __m256d alpha, __m256d dt, bool damping,
                          bool close_previous)
{
  __m256d v = _mm256_loadu_pd(vel + o);
  const __m256d f = _mm256_loadu_pd(force + o);
  if (close_previous)
    v = kick(v, f, h, alpha, damping);
  v = kick(v, f, h, alpha, damping);
  _mm256_storeu_pd(vel + o, v);
  _mm256_storeu_pd(pos + o,
                   _mm256_add_pd(_mm256_loadu_pd(pos + o), _mm256_mul_pd(v, dt)));
}

template <int dim>
void kick_drift(const cosserat::dem::KickDriftArguments& a, std::size_t first,
                std::size_t count)
{
  constexpr int spin_components = dim == 2 ? 1 : 3;
  const bool damping = a.alpha > 0;
  const __m256d alpha = _mm256_set1_pd(a.alpha), half_dt = _mm256_set1_pd(a.half_dt),
                dt = _mm256_set1_pd(a.dt);
  for (std::size_t p = first; p < first + count; p += 4)
  {
    const __m256d hm = _mm256_div_pd(half_dt, _mm256_loadu_pd(a.m + p));
    const __m256d hi = _mm256_div_pd(half_dt, _mm256_loadu_pd(a.inertia + p));
    // h/m of each particle repeated over its components.
    __m256d hv[dim], hw[spin_components];
    if constexpr (dim == 3)
    {
      hv[0] = _mm256_permute4x64_pd(hm, 0x40); // 0 0 0 1
      hv[1] = _mm256_permute4x64_pd(hm, 0xA5); // 1 1 2 2
      hv[2] = _mm256_permute4x64_pd(hm, 0xFE); // 2 3 3 3
      hw[0] = _mm256_permute4x64_pd(hi, 0x40);
      hw[1] = _mm256_permute4x64_pd(hi, 0xA5);
      hw[2] = _mm256_permute4x64_pd(hi, 0xFE);
    }
    else
    {
      hv[0] = _mm256_permute4x64_pd(hm, 0x50); // 0 0 1 1
      hv[1] = _mm256_permute4x64_pd(hm, 0xFA); // 2 2 3 3
      hw[0] = hi;
    }
    for (int r = 0; r < dim; ++r)
      kick_and_move(a.v, a.f, a.x, p * dim + 4 * r, hv[r], alpha, dt, damping,
                    a.close_previous);
    for (int r = 0; r < spin_components; ++r)
      kick_and_move(a.w, a.torque, a.rotation, p * spin_components + 4 * r, hw[r], alpha,
                    dt, damping, a.close_previous);
  }
}
} // namespace

namespace cosserat::dem
{
void kick_drift_lanes4_2d(const KickDriftArguments& a, std::size_t first,
                          std::size_t count)
{
  kick_drift<2>(a, first, count);
}
void kick_drift_lanes4_3d(const KickDriftArguments& a, std::size_t first,
                          std::size_t count)
{
  kick_drift<3>(a, first, count);
}
} // namespace cosserat::dem
