#pragma once
/**
 * @file
 * Micro-macro averaging of seed §2.3 over a circle (2D) or sphere (3D):
 * stress by Bardet & Vardoulakis (eq. 2.16) with its skew part, strain rate
 * by best fit (eqs. 2.18-2.20) and by the equivalent continuum on a Delaunay
 * tessellation (eq. 2.17, CGAL), rotation by the boundary average
 * (eqs. 2.21-2.24), and the mapping of these averages onto a grid.
 *
 * Stresses are tension positive (compression negative), in Pa.
 */

#include "dem/engine/particle_snapshot.h"

#include <array>
#include <string>
#include <vector>

namespace cosserat::dem
{
template <int dim>
using Tensor = std::array<std::array<double, dim>, dim>;

/// Averaged stress in a circle or sphere.
template <int dim>
struct StressAverage
{
  /// sigma_ij = 1/V sum_c x_i^c f_j^c (compression negative) [Pa], V the
  /// averaging volume: the continuum stress, comparable with wall stresses.
  Tensor<dim> sigma{};
  /// Solid volume of the particles inside the averaging volume [m^3]. The
  /// seed's V (§2.3.1) is this volume: its stress is sigma times
  /// region_volume/volume = sigma/(1 - n); the ratios s/sigma are the same.
  double volume = 0;
  /// Volume of the averaging circle (per unit thickness) or sphere [m^3].
  double region_volume = 0;
  std::size_t n_contacts = 0;
  /// Largest skew-symmetric component |(sigma - sigma^T)/2| [Pa].
  double skew = 0;
  /// Most and least compressive principal stresses of sym(sigma) [Pa].
  double sigma_1 = 0, sigma_3 = 0;
};

/// Stress of eq. 2.16 over the ball of diameter @p diameter at @p centre:
/// contacts whose contact point lies inside, V the solid volume inside.
template <int dim>
StressAverage<dim> average_stress(const ParticleSnapshot<dim>& sim,
                                  const Vec<dim>& centre, double diameter);

/// Best-fit velocity gradient L (v ~ v0 + L (x - x0)) of the particles whose
/// centres lie in the ball (eqs. 2.18-2.20); D = sym(L). Needs dim+1 particles.
template <int dim>
Tensor<dim> best_fit_velocity_gradient(const ParticleSnapshot<dim>& sim,
                                       const Vec<dim>& centre, double diameter,
                                       std::size_t* n_used = nullptr);
/// The same from given positions and velocities.
template <int dim>
Tensor<dim> best_fit_velocity_gradient(const std::vector<Vec<dim>>& x,
                                       const std::vector<Vec<dim>>& v);

/// Volume-weighted mean of the simplex velocity gradients of eq. 2.17 on the
/// Delaunay tessellation of the particle centres inside the ball.
template <int dim>
Tensor<dim> delaunay_velocity_gradient(const ParticleSnapshot<dim>& sim,
                                       const Vec<dim>& centre, double diameter,
                                       std::size_t* n_simplices = nullptr);
/// The same from given positions and velocities.
template <int dim>
Tensor<dim> delaunay_velocity_gradient(const std::vector<Vec<dim>>& x,
                                       const std::vector<Vec<dim>>& v,
                                       std::size_t* n_simplices = nullptr);

/**
 * Rotation (angular velocity) of a circle/sphere of radius @p radius at
 * @p centre from the particles it intersects (eqs. 2.21-2.23 in 2D). Each
 * intersected particle contributes at the point of the circle nearest to
 * its centre, weighted by the fraction of the circle (2D: alpha/2pi) or of
 * the sphere (3D: the cap area (1 - cos(alpha/2))/2) inside it. A particle
 * enclosing the whole circle contributes its own spin. The sum is divided
 * by the sum of the weights (the covered fraction of the circle), so a
 * rigidly rotating assembly gives its rotation; eq. 2.23 divides by the whole
 * circle, which is the same only where the particles cover it. In 3D each
 * contribution is multiplied by 3/2 (the surface mean of (I - e e) is 2/3 I),
 * and the weights are the cap areas, not the 1/2 sin(alpha/2) printed as
 * eq. 2.24, which vanishes for a particle enclosing the sphere.
 */
template <int dim>
Spin<dim> average_rotation(const ParticleSnapshot<dim>& sim, const Vec<dim>& centre,
                           double radius);

/// Principal values (ascending) of a symmetric 2x2 or 3x3 tensor.
template <int dim>
std::array<double, dim> symmetric_eigenvalues(const Tensor<dim>& t);

/// One grid point of mapped averages.
template <int dim>
struct GridAverage
{
  Vec<dim> point;
  StressAverage<dim> stress;
  Tensor<dim> velocity_gradient{}; ///< best fit
  Spin<dim> rotation{};
  double solid_fraction = 0; ///< solid volume / averaging volume
};

/// Averages on a regular grid of spacing @p spacing over [lo, hi] with
/// averaging diameter @p diameter.
template <int dim>
std::vector<GridAverage<dim>> map_to_grid(const ParticleSnapshot<dim>& sim,
                                          const Vec<dim>& lo, const Vec<dim>& hi,
                                          double spacing, double diameter);

/// Write grid averages as CSV (stress in kPa, compression negative) and VTU.
template <int dim>
void write_grid_csv(const std::string& path, const std::vector<GridAverage<dim>>& g);
template <int dim>
void write_grid_vtu(const std::string& path, const std::vector<GridAverage<dim>>& g);

/// Row of the stress-asymmetry study (Table 2.1).
struct AsymmetryRow
{
  double diameter_over_d50;
  double inside_s_sigma1, inside_s_sigma3;
  double outside_s_sigma1, outside_s_sigma3;
  std::size_t n_inside, n_outside;
};

/**
 * Table 2.1: median s/|sigma_1| and s/|sigma_3| over averaging centres inside
 * and outside the shear band for averaging diameters @p ratios times d50.
 * Candidate centres lie on a grid of spacing d50 at least 2.5 d50 inside
 * [lo, hi]; the band is where the mean particle spin magnitude within 2 d50
 * is in the top fifth, outside where it is in the bottom two fifths.
 */
template <int dim>
std::vector<AsymmetryRow>
stress_asymmetry_study(const ParticleSnapshot<dim>& sim, const Vec<dim>& lo,
                       const Vec<dim>& hi,
                       const std::vector<double>& ratios = {4.0, 2.0, 1.2});

/// Intersection of two balls (2D: area, as volume per unit thickness) [m^3].
template <int dim>
double ball_intersection_volume(double R, double r, double d);
// The same from the engine's current state (a snapshot of it).
template <int dim>
StressAverage<dim> average_stress(const Simulation<dim>& sim, const Vec<dim>& centre,
                                  double diameter)
{
  return average_stress<dim>(snapshot_of(sim), centre, diameter);
}
template <int dim>
Tensor<dim> best_fit_velocity_gradient(const Simulation<dim>& sim, const Vec<dim>& centre,
                                       double diameter, std::size_t* n_used = nullptr)
{
  return best_fit_velocity_gradient<dim>(snapshot_of(sim), centre, diameter, n_used);
}
template <int dim>
Tensor<dim> delaunay_velocity_gradient(const Simulation<dim>& sim, const Vec<dim>& centre,
                                       double diameter,
                                       std::size_t* n_simplices = nullptr)
{
  return delaunay_velocity_gradient<dim>(snapshot_of(sim), centre, diameter, n_simplices);
}
template <int dim>
Spin<dim> average_rotation(const Simulation<dim>& sim, const Vec<dim>& centre,
                           double radius)
{
  return average_rotation<dim>(snapshot_of(sim), centre, radius);
}
template <int dim>
std::vector<GridAverage<dim>> map_to_grid(const Simulation<dim>& sim, const Vec<dim>& lo,
                                          const Vec<dim>& hi, double spacing,
                                          double diameter)
{
  return map_to_grid<dim>(snapshot_of(sim), lo, hi, spacing, diameter);
}
template <int dim>
std::vector<AsymmetryRow>
stress_asymmetry_study(const Simulation<dim>& sim, const Vec<dim>& lo, const Vec<dim>& hi,
                       const std::vector<double>& ratios = {4.0, 2.0, 1.2})
{
  return stress_asymmetry_study<dim>(snapshot_of(sim), lo, hi, ratios);
}
} // namespace cosserat::dem
