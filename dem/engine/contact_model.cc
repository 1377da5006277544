#include "dem/engine/contact_model.h"

#include <array>
#include <cmath>
#include <stdexcept>

namespace cosserat::dem
{
double damping_ratio(double e)
{
  if (e >= 1.0)
    return 0.0;
  if (e <= 0.0)
    return 1.0;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

double hertz_restitution(double alpha)
{
  // x'' = -x^{3/2} - alpha x^{1/4} x', x(0) = 0, x'(0) = 1 (overlap in units of
  // the impact's scale, time in the matching unit), RK4 until x returns to 0.
  auto acc = [alpha](double x, double v)
  {
    const double xp = x > 0 ? x : 0.0;
    return -xp * std::sqrt(xp) - alpha * std::sqrt(std::sqrt(xp)) * v;
  };
  const double h = 2e-4;
  double x = 0, v = 1;
  for (int k = 0; k < 10000000; ++k)
  {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (k > 0 && xn <= 0)
    {
      // Separation between the two states: interpolate the speed in x.
      const double s = x / (x - xn);
      return -(v + s * (vn - v));
    }
    x = xn;
    v = vn;
  }
  return 0.0;
}

double hertz_damping_ratio(double e)
{
  if (e >= 1.0)
    return 0.0;
  // Cache: the same few restitutions (particles, walls) are asked for at
  // every force evaluation.
  struct Entry
  {
    double e = -1, zeta = 0;
  };
  static thread_local std::array<Entry, 4> cache;
  static thread_local unsigned int next = 0;
  for (const auto& c : cache)
    if (c.e == e)
      return c.zeta;
  // alpha of the Tsuji form b = alpha sqrt(m k_hz) delta^{1/4}; e(alpha) falls
  // monotonically from 1: bracket, then bisect.
  double lo = 0, hi = 1;
  while (hertz_restitution(hi) > e && hi < 1e6)
    hi *= 2;
  for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it)
  {
    const double mid = 0.5 * (lo + hi);
    (hertz_restitution(mid) > e ? lo : hi) = mid;
  }
  const double alpha = 0.5 * (lo + hi);
  // The kernel's dashpot is 2 zeta sqrt(m k) with the tangent stiffness
  // k = 3/2 k_hz delta^{1/2}: alpha = 2 zeta sqrt(3/2).
  const double zeta = alpha / (2 * std::sqrt(1.5));
  cache[next] = {e, zeta};
  next = (next + 1) % cache.size();
  return zeta;
}

double contact_damping_ratio(NormalLaw law, double e)
{
  return law == NormalLaw::hertz ? hertz_damping_ratio(e) : damping_ratio(e);
}

NormalCoefficients particle_contact_coefficients(const ContactParameters& p)
{
  NormalCoefficients c;
  c.law = p.normal_law;
  c.k_lin = p.normal_stiffness;
  c.e_star = p.youngs_modulus / (2.0 * (1.0 - p.poisson_ratio * p.poisson_ratio));
  c.zeta = contact_damping_ratio(p.normal_law, p.restitution);
  return c;
}

NormalCoefficients wall_contact_coefficients(const ContactParameters& p)
{
  NormalCoefficients c = particle_contact_coefficients(p);
  const double particle_compliance =
      (1.0 - p.poisson_ratio * p.poisson_ratio) / p.youngs_modulus;
  switch (p.wall_material)
  {
  case WallMaterial::particle:
    break;
  case WallMaterial::rigid:
    c.k_lin = 2.0 * p.normal_stiffness;
    c.e_star = 1.0 / particle_compliance;
    break;
  case WallMaterial::own:
    c.k_lin = 1.0 / (1.0 / (2.0 * p.normal_stiffness) + 1.0 / p.wall_normal_stiffness);
    c.e_star =
        1.0 / (particle_compliance + (1.0 - p.wall_poisson_ratio * p.wall_poisson_ratio) /
                                         p.wall_youngs_modulus);
    break;
  }
  if (p.wall_restitution >= 0)
    c.zeta = contact_damping_ratio(p.normal_law, p.wall_restitution);
  return c;
}

namespace
{
Registry<ContactSubModelEntry> make_family(ContactSubModelFamily family)
{
  Registry<ContactSubModelEntry> r;
  switch (family)
  {
  case ContactSubModelFamily::normal:
    r.add({"linear", "linear spring k_n delta (eq. 2.5)", int(NormalLaw::linear)});
    r.add({"hertz", "Hertz k_hz delta^{3/2}, k_hz = 4/3 E* sqrt(R*) (eq. 2.6)",
           int(NormalLaw::hertz)});
    break;
  case ContactSubModelFamily::damping:
    r.add({"restitution",
           "normal dashpot 2 zeta sqrt(m* k) with zeta from the coefficient of "
           "restitution (linear: exact; Hertz: the Tsuji form with the exact "
           "restitution); the tangential dashpot uses the same zeta",
           0});
    break;
  case ContactSubModelFamily::tangential:
    r.add({"incremental",
           "incremental tangential force dF_t = -k_t dxi with k_t = ratio times the "
           "normal tangent stiffness, the stored force rotated with the contact frame "
           "and scaled by k_t(new)/k_t(old) where k_t falls, capped by Coulomb's mu F_n "
           "(eqs. 2.7-2.8; Mindlin-type, as Thornton's and Di Renzo & Di Maio's schemes)",
           int(TangentialModel::incremental)});
    r.add({"linear history",
           "total spring F_t = -k_t xi on the accumulated tangential displacement, "
           "rotated with the contact frame, capped by Coulomb's mu F_n; with a Hertz "
           "law k_t grows with the overlap and small-angle impacts can gain energy",
           int(TangentialModel::linear_history)});
    break;
  case ContactSubModelFamily::rolling:
  case ContactSubModelFamily::torsion:
    r.add({"none", "no resistance", int(ResistanceModel::none)});
    r.add({"spring dashpot slider",
           family == ContactSubModelFamily::rolling
               ? "rolling spring k_r = ratio k_t with dashpot, capped by mu_r F_n "
                 "(eqs. 2.9-2.10)"
               : "torsion spring k_o = ratio k_t with dashpot, capped by mu_o F_n "
                 "(eq. 2.11, 3D)",
           int(ResistanceModel::spring_dashpot_slider)});
    break;
  case ContactSubModelFamily::wall:
    r.add({"particle",
           "a wall is a flat particle of the particles' material (Hertz E* = "
           "E/(2(1-nu^2)), linear k = k_n)",
           int(WallMaterial::particle)});
    r.add({"rigid",
           "only the particle is compliant (Hertz E* = E/(1-nu^2), linear k = 2 k_n, "
           "the particle's own spring)",
           int(WallMaterial::rigid)});
    r.add({"own",
           "the walls' own E, nu (Hertz, 1/E* = (1-nu^2)/E + (1-nu_w^2)/E_w) or "
           "stiffness k_w in series with 2 k_n (linear)",
           int(WallMaterial::own)});
    break;
  }
  return r;
}

const std::string& entry_name(ContactSubModelFamily family, int id)
{
  for (const auto& e : contact_sub_models(family).entries())
    if (e.id == id)
      return e.name;
  throw std::logic_error("a contact sub-model without a registered name");
}
} // namespace

const Registry<ContactSubModelEntry>& contact_sub_models(ContactSubModelFamily family)
{
  static const std::array<Registry<ContactSubModelEntry>, 6> families = {
      make_family(ContactSubModelFamily::normal),
      make_family(ContactSubModelFamily::damping),
      make_family(ContactSubModelFamily::tangential),
      make_family(ContactSubModelFamily::rolling),
      make_family(ContactSubModelFamily::torsion),
      make_family(ContactSubModelFamily::wall)};
  return families[static_cast<std::size_t>(family)];
}

ContactModel ContactModel::compose(const ContactParameters& p, int dim)
{
  ContactModel m;
  m.normal = p.normal_law;
  m.tangential = p.tangential_model;
  m.wall = p.wall_material;
  if (p.rolling_friction > 0.0 && p.rolling_stiffness_ratio > 0.0)
    m.rolling = ResistanceModel::spring_dashpot_slider;
  if (dim == 3 && p.torsion_friction > 0.0 && p.torsion_stiffness_ratio > 0.0)
    m.torsion = ResistanceModel::spring_dashpot_slider;
  m.particle_pair = particle_contact_coefficients(p);
  m.particle_wall = wall_contact_coefficients(p);
  return m;
}

std::string ContactModel::description() const
{
  using F = ContactSubModelFamily;
  return "normal " + entry_name(F::normal, int(normal)) + ", damping restitution, " +
         "tangential " + entry_name(F::tangential, int(tangential)) + ", rolling " +
         entry_name(F::rolling, int(rolling)) + ", torsion " +
         entry_name(F::torsion, int(torsion)) + ", walls " +
         entry_name(F::wall, int(wall));
}
} // namespace cosserat::dem
