#pragma once
/**
 * @file
 * The sub-models of contact_model.h as inline kernels, and their composition
 * contact_kernel(), evaluated once per touching contact and step by the
 * force loop of simulation.cc. The normal model is a template parameter (one
 * force loop per normal model, chosen once per evaluation); rolling and
 * torsion are switched by flags that are constant over an evaluation.
 *
 * contact_batch_body.h repeats the normal, damping and tangential models
 * operation for operation on SIMD lanes: a change here must be made there.
 */

#include "dem/engine/contact_model.h"
#include "dem/engine/vec.h"

#include <cmath>

namespace cosserat::dem
{
namespace contact_kernels
{
/// Remove the normal part of a spring and keep its length: the spring
/// follows the rotation of the contact frame (objectivity).
template <int dim>
inline void rotate_into_plane(Vec<dim>& s, const Vec<dim>& n)
{
  const double l2 = norm_squared(s);
  if (l2 == 0.0)
    return;
  s -= dot(s, n) * n;
  const double l2n = norm_squared(s);
  if (l2n > 0.0)
    s *= std::sqrt(l2 / l2n);
}

/// What a contact exerts.
template <int dim>
struct KernelResult
{
  Vec<dim> force; ///< on i
  Spin<dim> torque_i{};
  Spin<dim> torque_j{};
  double normal_force; ///< signed magnitude along n
  double stiffness;    ///< normal tangent stiffness
  double damping;      ///< normal dashpot coefficient
};

/// Normal model "linear": F = k_n delta, tangent stiffness k_n.
struct LinearNormal
{
  static void spring(const NormalCoefficients& c, double, double delta, double& k,
                     double& f_el)
  {
    k = c.k_lin;
    f_el = k * delta;
  }
};

/// Normal model "hertz": F = k_hz delta^{3/2}, tangent 3/2 k_hz delta^{1/2}.
struct HertzNormal
{
  static void spring(const NormalCoefficients& c, double r_eff, double delta, double& k,
                     double& f_el)
  {
    const double k_hz = 4.0 / 3.0 * c.e_star * std::sqrt(r_eff);
    const double sd = std::sqrt(delta);
    f_el = k_hz * delta * sd;
    k = 1.5 * k_hz * sd;
  }
};

/// The normal model of @p c chosen at run time (energies, time steps).
inline void normal_spring(const NormalCoefficients& c, double r_eff, double delta,
                          double& k, double& f_el)
{
  if (c.law == NormalLaw::linear)
    LinearNormal::spring(c, r_eff, delta, k, f_el);
  else
    HertzNormal::spring(c, r_eff, delta, k, f_el);
}

/// Damping model "restitution": the dashpot 2 zeta sqrt(m* k) of a spring k.
inline double dashpot(double zeta, double m_eff, double k)
{
  return zeta > 0 ? 2.0 * zeta * std::sqrt(m_eff * k) : 0.0;
}

/**
 * Tangential models "incremental" and "linear history": the spring @p s (a
 * displacement, the elastic force being -k_t s) is turned into the tangent
 * plane and, in 3D, spun with the pair about the normal; the incremental
 * model then scales it by k_t(old)/k_t where the stiffness @p kt_old of the
 * last update is lower (a growing overlap leaves the stored force as it
 * was; a shrinking one scales the force by k_t/k_t(old)), which is exact x 1
 * for a constant k_t. The spring advances by v_t dt, its force
 * -k_t s - b_t v_t is capped by mu F_n (the spring shrunk to the cap), and
 * the force and the torques of the lever arms a_i, a_j are added to @p out.
 */
template <int dim>
inline void
tangential_spring(const ContactParameters& p, bool incremental, double zeta, double kt,
                  const Vec<dim>& n, const Vec<dim>& vij, double vn, const Spin<dim>& wi,
                  const Spin<dim>& wj, double a_i, double a_j, double m_eff, double cap,
                  Vec<dim>& s, double& kt_old, double dt, KernelResult<dim>& out)
{
  const Vec<dim> vt = vij - vn * n;
  rotate_into_plane(s, n);
  if constexpr (dim == 3)
  {
    // Spin the spring with the pair about the normal (the mean spin's
    // normal component): with the projection above the history follows a
    // rigid rotation of the contact exactly (objectivity in 3D).
    const double angle = 0.5 * dt * (dot(n, wi) + dot(n, wj));
    if (angle != 0.0)
    {
      // Angles per step are tiny (|angle| < 1e-2 at any stable step):
      // cos, sin to second order, error below 1e-8 per step.
      const double c = 1.0 - 0.5 * angle * angle;
      s = c * s + angle * cross(n, s);
    }
  }
  if (incremental)
  {
    s *= kt_old < kt ? kt_old / kt : 1.0;
    kt_old = kt;
  }
  s += dt * vt;
  const double bt = p.tangential_damping ? dashpot(zeta, m_eff, kt) : 0.0;
  Vec<dim> ft = -kt * s - bt * vt;
  const double ft2 = norm_squared(ft);
  if (ft2 > cap * cap)
  {
    ft *= cap / std::sqrt(ft2);
    s = (-1.0 / kt) * (ft + bt * vt);
  }
  out.force += ft;
  const auto nxf = cross(n, ft);
  out.torque_i = -a_i * nxf;
  out.torque_j = -a_j * nxf;
}

/// Rolling model "spring dashpot slider" (eqs. 2.9-2.10) on the spring @p s.
template <int dim>
inline void sds_rolling(const ContactParameters& p, double zeta, double kt,
                        const Vec<dim>& n, const Spin<dim>& wi, const Spin<dim>& wj,
                        double a_red, double m_eff, double fn_cap, Vec<dim>& s, double dt,
                        KernelResult<dim>& out)
{
  const double kr = p.rolling_stiffness_ratio * kt;
  const Vec<dim> vr = -a_red * (cross(n, wi) - cross(n, wj)); // eq. 2.10
  rotate_into_plane(s, n);
  s += dt * vr;
  const double br = dashpot(zeta, m_eff, kr);
  Vec<dim> fr = -kr * s - br * vr;
  const double fr2 = norm_squared(fr);
  const double cap = p.rolling_friction * fn_cap;
  if (fr2 > cap * cap)
  {
    fr *= cap / std::sqrt(fr2);
    s = (-1.0 / kr) * (fr + br * vr);
  }
  const auto q = a_red * cross(n, fr);
  out.torque_i += q;
  out.torque_j -= q;
}

/// Torsion model "spring dashpot slider" (eq. 2.11, 3D) on the spring @p s.
inline void sds_torsion(const ContactParameters& p, double zeta, double kt,
                        const Vec<3>& n, const Vec<3>& wi, const Vec<3>& wj, double a_red,
                        double m_eff, double fn_cap, double& s, double dt,
                        KernelResult<3>& out)
{
  const double ko = p.torsion_stiffness_ratio * kt;
  const double sp = a_red * (dot(n, wi) - dot(n, wj)); // eq. 2.11
  s += dt * sp;
  const double bo = dashpot(zeta, m_eff, ko);
  double fo = -ko * s - bo * sp;
  const double cap = p.torsion_friction * fn_cap;
  if (std::abs(fo) > cap)
  {
    fo = std::copysign(cap, fo);
    s = -(fo + bo * sp) / ko;
  }
  out.torque_i += (a_red * fo) * n;
  out.torque_j -= (a_red * fo) * n;
}

/**
 * One contact, composed of the sub-models (@p incremental: the tangential
 * model): n from j to i, overlap delta,
 * relative surface velocity v_ij (eq. 2.8), spins, corrected radii a_i, a_j
 * (a_j = 0 and a_red = a_i for a wall), m_eff the reduced mass (used only
 * with damping) and r_eff the reduced radius (used only by Hertz).
 */
template <int dim, class Normal>
[[gnu::always_inline]] inline KernelResult<dim>
contact_kernel(const ContactParameters& p, const NormalCoefficients& nc, bool incremental,
               bool rolling, bool torsion, const Vec<dim>& n, double delta,
               const Vec<dim>& vij, const Spin<dim>& wi, const Spin<dim>& wj, double a_i,
               double a_j, double a_red, double m_eff, double r_eff, double mu,
               ContactHistory<dim>& h, double dt)
{
  KernelResult<dim> out;
  const double zeta = nc.zeta;
  const double vn = dot(n, vij);
  double k, f_el;
  Normal::spring(nc, r_eff, delta, k, f_el);
  const double b = dashpot(zeta, m_eff, k);
  const double fn = f_el - b * vn; // delta_dot = -vn
  const double fn_cap = fn > 0 ? fn : 0.0;
  out.normal_force = fn;
  out.stiffness = k;
  out.damping = b;
  out.force = fn * n;

  const double kt = p.tangential_stiffness_ratio * k;
  if (kt > 0.0)
    tangential_spring<dim>(p, incremental, zeta, kt, n, vij, vn, wi, wj, a_i, a_j, m_eff,
                           mu * fn_cap, h.tangential, h.tangential_stiffness, dt, out);
  if (rolling)
    sds_rolling<dim>(p, zeta, kt, n, wi, wj, a_red, m_eff, fn_cap, h.rolling, dt, out);
  if constexpr (dim == 3)
  {
    if (torsion)
      sds_torsion(p, zeta, kt, n, wi, wj, a_red, m_eff, fn_cap, h.torsion, dt, out);
  }
  return out;
}
} // namespace contact_kernels
} // namespace cosserat::dem
