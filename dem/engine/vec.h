#pragma once
/**
 * @file
 * Small fixed-size vectors for the DEM engine and the dimension-dependent
 * rotational quantities: in 2D a spin is a scalar (about the out-of-plane
 * axis), in 3D a vector.
 */

#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>

namespace cosserat::dem
{
/// A view of a contiguous array: elements can be read (and, for a non-const
/// T, changed) but not added or removed.
template <typename T>
class Span
{
public:
  Span() = default;
  Span(T* data, std::size_t size) : p(data), n(size) {}
  /// A view of non-const elements is also a view of const ones.
  template <typename U, typename = std::enable_if_t<std::is_same_v<const U, T>>>
  Span(const Span<U>& o) : p(o.data()), n(o.size())
  {
  }
  T& operator[](std::size_t i) const { return p[i]; }
  std::size_t size() const { return n; }
  bool empty() const { return n == 0; }
  T* data() const { return p; }
  T* begin() const { return p; }
  T* end() const { return p + n; }
  T& front() const { return p[0]; }
  T& back() const { return p[n - 1]; }

private:
  T* p = nullptr;
  std::size_t n = 0;
};

/// A vector of dim components.
template <int dim>
struct Vec
{
  std::array<double, dim> c{};

  double& operator[](int i) { return c[i]; }
  double operator[](int i) const { return c[i]; }

  Vec& operator+=(const Vec& o)
  {
    for (int d = 0; d < dim; ++d)
      c[d] += o.c[d];
    return *this;
  }
  Vec& operator-=(const Vec& o)
  {
    for (int d = 0; d < dim; ++d)
      c[d] -= o.c[d];
    return *this;
  }
  Vec& operator*=(double s)
  {
    for (int d = 0; d < dim; ++d)
      c[d] *= s;
    return *this;
  }
};

template <int dim>
inline Vec<dim> operator+(Vec<dim> a, const Vec<dim>& b)
{
  return a += b;
}
template <int dim>
inline Vec<dim> operator-(Vec<dim> a, const Vec<dim>& b)
{
  return a -= b;
}
template <int dim>
inline Vec<dim> operator-(Vec<dim> a)
{
  return a *= -1.0;
}
template <int dim>
inline Vec<dim> operator*(double s, Vec<dim> a)
{
  return a *= s;
}
template <int dim>
inline Vec<dim> operator*(Vec<dim> a, double s)
{
  return a *= s;
}
template <int dim>
inline double dot(const Vec<dim>& a, const Vec<dim>& b)
{
  double s = 0;
  for (int d = 0; d < dim; ++d)
    s += a.c[d] * b.c[d];
  return s;
}
template <int dim>
inline double norm_squared(const Vec<dim>& a)
{
  return dot(a, a);
}
template <int dim>
inline double norm(const Vec<dim>& a)
{
  return std::sqrt(dot(a, a));
}

inline Vec<3> cross(const Vec<3>& a, const Vec<3>& b)
{
  return {{{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0]}}};
}

/// Rotational quantity (spin, torque, rotational spring) of a dimension.
template <int dim>
using Spin = std::conditional_t<dim == 2, double, Vec<3>>;

/// n x w: in 2D w is the out-of-plane component.
inline Vec<2> cross(const Vec<2>& n, double w)
{
  return {{{n[1] * w, -n[0] * w}}};
}
/// l x f: the out-of-plane component in 2D.
inline double cross(const Vec<2>& l, const Vec<2>& f)
{
  return l[0] * f[1] - l[1] * f[0];
}
/// w x r for a 2D spin w.
inline Vec<2> cross(double w, const Vec<2>& r)
{
  return {{{-w * r[1], w * r[0]}}};
}

/// Component of a spin along a direction: zero in 2D (spins are normal to the plane).
inline double spin_along(const Vec<2>&, double)
{
  return 0.0;
}
inline double spin_along(const Vec<3>& n, const Vec<3>& w)
{
  return dot(n, w);
}

/// Spin with all components zero.
template <int dim>
inline Spin<dim> zero_spin()
{
  return Spin<dim>{};
}

inline double spin_norm(double w)
{
  return std::abs(w);
}
inline double spin_norm(const Vec<3>& w)
{
  return norm(w);
}
inline double spin_dot(double a, double b)
{
  return a * b;
}
inline double spin_dot(const Vec<3>& a, const Vec<3>& b)
{
  return dot(a, b);
}

/// A spin along the normal n (3D) of magnitude s; no such spin in 2D.
inline double spin_from_normal(const Vec<2>&, double)
{
  return 0.0;
}
inline Vec<3> spin_from_normal(const Vec<3>& n, double s)
{
  return s * n;
}

/// Component @p d of a spin in three-dimensional terms (2D: only d = 2 is non-zero).
inline double spin_component(double w, int d)
{
  return d == 2 ? w : 0.0;
}
inline double spin_component(const Vec<3>& w, int d)
{
  return w[d];
}

/// Volume of a ball of radius r: a disk of unit thickness in 2D [m^3].
template <int dim>
inline double ball_volume(double r)
{
  if constexpr (dim == 2)
    return M_PI * r * r;
  else
    return 4.0 / 3.0 * M_PI * r * r * r;
}
/// Moment of inertia factor I = f m r^2: 1/2 for a disk, 2/5 for a sphere.
template <int dim>
inline constexpr double inertia_factor()
{
  return dim == 2 ? 0.5 : 0.4;
}
} // namespace cosserat::dem
