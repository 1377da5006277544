#pragma once
/**
 * @file
 * A small forward-mode dual number with a fixed number of derivative
 * directions. The hypoplastic update is written once, templated on the
 * scalar, and evaluated with doubles (state only) or with duals (state plus
 * its exact derivative with respect to the strain increment).
 */

#include <array>
#include <cmath>

namespace cosserat::material
{
/// Value and N directional derivatives.
template <int N>
struct Dual
{
  double v = 0.0;
  std::array<double, N> d{};

  Dual() = default;
  Dual(double value) : v(value) {} // NOLINT: implicit from constants on purpose

  static Dual variable(double value, int direction)
  {
    Dual x(value);
    x.d[direction] = 1.0;
    return x;
  }

  Dual& operator+=(const Dual& b)
  {
    v += b.v;
    for (int i = 0; i < N; ++i)
      d[i] += b.d[i];
    return *this;
  }
  Dual& operator-=(const Dual& b)
  {
    v -= b.v;
    for (int i = 0; i < N; ++i)
      d[i] -= b.d[i];
    return *this;
  }
  Dual& operator*=(double s)
  {
    v *= s;
    for (int i = 0; i < N; ++i)
      d[i] *= s;
    return *this;
  }
};

template <int N>
inline Dual<N> operator+(Dual<N> a, const Dual<N>& b)
{
  return a += b;
}
template <int N>
inline Dual<N> operator-(Dual<N> a, const Dual<N>& b)
{
  return a -= b;
}
template <int N>
inline Dual<N> operator-(Dual<N> a)
{
  a *= -1.0;
  return a;
}
template <int N>
inline Dual<N> operator*(const Dual<N>& a, const Dual<N>& b)
{
  Dual<N> r(a.v * b.v);
  for (int i = 0; i < N; ++i)
    r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <int N>
inline Dual<N> operator*(double s, Dual<N> a)
{
  a *= s;
  return a;
}
template <int N>
inline Dual<N> operator*(Dual<N> a, double s)
{
  a *= s;
  return a;
}
template <int N>
inline Dual<N> operator+(Dual<N> a, double s)
{
  a.v += s;
  return a;
}
template <int N>
inline Dual<N> operator-(Dual<N> a, double s)
{
  a.v -= s;
  return a;
}
template <int N>
inline Dual<N> operator/(const Dual<N>& a, const Dual<N>& b)
{
  const double inv = 1.0 / b.v;
  Dual<N> r(a.v * inv);
  for (int i = 0; i < N; ++i)
    r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
  return r;
}
inline double exp(double x) { return std::exp(x); }
/// exp with its derivative.
template <int N>
inline Dual<N> exp(const Dual<N>& a)
{
  Dual<N> r(std::exp(a.v));
  for (int i = 0; i < N; ++i)
    r.d[i] = r.v * a.d[i];
  return r;
}

/// Value of a double or a dual.
inline double value(double x) { return x; }
template <int N>
inline double value(const Dual<N>& x)
{
  return x.v;
}

/// Euclidean norm from its square. At zero its derivative is set to zero:
/// the norm is even, so this is what a central difference gives there.
inline double norm_from_square(double s) { return std::sqrt(s); }
template <int N>
inline Dual<N> norm_from_square(const Dual<N>& s)
{
  Dual<N> r(std::sqrt(s.v));
  if (r.v > 0.0)
    for (int i = 0; i < N; ++i)
      r.d[i] = 0.5 * s.d[i] / r.v;
  return r;
}

} // namespace cosserat::material
