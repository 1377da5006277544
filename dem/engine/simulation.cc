#include "dem/engine/simulation.h"

#include "common/binary_io.h"
#include "dem/engine/contact_kernel.h"
#include "dem/engine/kick_drift.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace cosserat::dem
{
namespace
{
/**
 * Velocity and spin update over h of one particle, with Cundall's local
 * damping: each force and torque component is reduced by alpha times its
 * magnitude against the velocity (nothing where that component is zero).
 * Branch-free: the sign comes from copysign, the same bits as a branch.
 */
template <int dim>
[[gnu::always_inline]] inline void kick_one(Vec<dim>& v, Spin<dim>& w, Vec<dim> fi,
                                            Spin<dim> ti, double m, double inertia,
                                            double alpha, double h)
{
  if (alpha > 0)
  {
    for (int d = 0; d < dim; ++d)
      fi[d] -= v[d] != 0 ? std::copysign(alpha * std::abs(fi[d]), v[d]) : 0.0;
    if constexpr (dim == 2)
      ti -= w != 0 ? std::copysign(alpha * std::abs(ti), w) : 0.0;
    else
      for (int d = 0; d < 3; ++d)
        ti[d] -= w[d] != 0 ? std::copysign(alpha * std::abs(ti[d]), w[d]) : 0.0;
  }
  v += (h / m) * fi;
  w += (h / inertia) * ti;
}
} // namespace

template <int dim>
Simulation<dim>::Simulation(const ContactParameters& parameters) : contact(parameters)
{
}

template <int dim>
std::uint32_t Simulation<dim>::add_particle(const V& xx, double radius, const V& vv,
                                            const S& ww)
{
  if (!(radius > 0))
    throw std::invalid_argument("particle radius must be positive");
  x.push_back(xx);
  v.push_back(vv);
  w.push_back(ww);
  f.push_back(V{});
  torque.push_back(S{});
  r.push_back(radius);
  const double mass = contact.density * ball_volume<dim>(radius);
  m.push_back(mass);
  inertia.push_back(inertia_factor<dim>() * mass * radius * radius);
  external_force.push_back(V{});
  fixed.push_back(0);
  rotation.push_back(S{});
  if (has_periods)
    image_offset.push_back(V{});
  neighbours_valid = false;
  forces_valid = false;
  return static_cast<std::uint32_t>(x.size() - 1);
}

template <int dim>
unsigned int Simulation<dim>::add_wall(const Wall<dim>& wall)
{
  Wall<dim> wl = wall;
  const double l = norm(wl.normal);
  if (!(l > 0))
    throw std::invalid_argument("wall normal must be non-zero");
  wl.normal *= 1.0 / l;
  walls_.push_back(wl);
  neighbours_valid = false;
  forces_valid = false;
  return static_cast<unsigned int>(walls_.size() - 1);
}

template <int dim>
void Simulation<dim>::set_radius(std::uint32_t i, double rr)
{
  if (!(rr > 0))
    throw std::invalid_argument("particle radius must be positive");
  r[i] = rr;
  m[i] = contact.density * ball_volume<dim>(rr);
  inertia[i] = inertia_factor<dim>() * m[i] * rr * rr;
  // The neighbour and wall lists hold the pairs within the radii plus the
  // skin at the last build: a larger radius can reach beyond them.
  neighbours_valid = false;
  forces_valid = false;
}

template <int dim>
void Simulation<dim>::scale_radii(double factor)
{
  for (std::size_t i = 0; i < r.size(); ++i)
    set_radius(static_cast<std::uint32_t>(i), r[i] * factor);
  neighbours_valid = false;
  forces_valid = false;
}

template <int dim>
unsigned int Simulation<dim>::threads() const
{
#ifdef _OPENMP
  return n_threads > 0 ? n_threads : static_cast<unsigned int>(omp_get_max_threads());
#else
  return 1;
#endif
}

template <int dim>
double Simulation<dim>::critical_time_step(double reference_overlap) const
{
  const NormalCoefficients pc = particle_contact_coefficients(contact),
                           wc = wall_contact_coefficients(contact);
  auto t_of = [&](double k, double mass, double zeta)
  {
    const double b = 2.0 * zeta * std::sqrt(mass * k);
    const double om =
        std::sqrt(k / mass + (b / (2 * mass)) * (b / (2 * mass))); // eq. 2.13
    return M_PI / om;                                              // eq. 2.12
  };
  double t = std::numeric_limits<double>::max();
  if (m.empty())
    return t;
  const double m_min = *std::min_element(m.begin(), m.end());
  const double r_min = *std::min_element(r.begin(), r.end());
  const bool with_walls = !walls_.empty();
  const double delta_ref = std::max(reference_overlap, 1e-12);
  double k, fe;
  // The lightest pair, and the lightest particle on a wall; for the linear
  // law (constant stiffness) these bound every contact.
  contact_kernels::normal_spring(pc, 0.5 * r_min, delta_ref, k, fe);
  t = t_of(k, 0.5 * m_min, pc.zeta);
  if (with_walls)
  {
    contact_kernels::normal_spring(wc, r_min, delta_ref, k, fe);
    t = std::min(t, t_of(k, m_min, wc.zeta));
  }
  if (contact.normal_law == NormalLaw::hertz)
    for (const auto& c : contacts())
    {
      const double ri = r[c.i];
      double delta, r_eff, mass;
      const bool wall = c.j < 0;
      if (!wall)
      {
        delta = ri + r[c.j] - norm(c.separation);
        r_eff = ri * r[c.j] / (ri + r[c.j]);
        mass = m[c.i] * m[c.j] / (m[c.i] + m[c.j]);
      }
      else
      {
        const auto& wl = walls_[-c.j - 1];
        delta = ri - dot(x[c.i] - wl.point, wl.normal);
        r_eff = ri;
        mass = m[c.i];
      }
      if (delta <= 0)
        continue;
      contact_kernels::normal_spring(wall ? wc : pc, r_eff, delta, k, fe);
      t = std::min(t, t_of(k, mass, (wall ? wc : pc).zeta));
    }
  return t;
}

double hertz_contact_duration(double k_hz, double m, double v)
{
  // Duration of an elastic Hertz impact: t_c = 2.94328 delta_max / v.
  return 2.94328 * hertz_max_overlap(k_hz, m, v) / v;
}

double hertz_max_overlap(double k_hz, double m, double v)
{
  return std::pow(1.25 * m * v * v / k_hz, 0.4);
}

template <int dim>
TimeStepEstimate Simulation<dim>::automatic_time_step(double safety,
                                                      double v_impact) const
{
  TimeStepEstimate out;
  if (m.empty())
  {
    out.dt = out.critical = std::numeric_limits<double>::max();
    out.reason = "no particles";
    return out;
  }
  const double m_min = *std::min_element(m.begin(), m.end());
  const double r_min = *std::min_element(r.begin(), r.end());
  std::ostringstream why;
  if (contact.normal_law == NormalLaw::linear)
  {
    out.critical = critical_time_step();
    why << "linear contacts of the lightest pair, k_n = " << contact.normal_stiffness
        << " N/m";
    out.critical_reason = why.str();
    out.dt = safety * out.critical;
    std::ostringstream s;
    s << "Time step safety factor " << safety << " times the critical step "
      << out.critical << " s (eqs. 2.12-2.13, " << out.critical_reason << ")";
    out.reason = s.str();
    return out;
  }
  // Hertz: the stiffness grows with the overlap. The lightest pair (and the
  // lightest particle on a wall) at the overlap of an impact at v_impact, or
  // at the current contacts.
  struct Impact
  {
    const char* what;
    double k_hz, mass;
  };
  std::vector<Impact> impacts;
  {
    const NormalCoefficients pc = particle_contact_coefficients(contact);
    impacts.push_back({"the lightest pair",
                       4.0 / 3.0 * pc.e_star * std::sqrt(0.5 * r_min), 0.5 * m_min});
    if (!walls_.empty())
    {
      const NormalCoefficients wc = wall_contact_coefficients(contact);
      impacts.push_back({"the lightest particle on a wall",
                         4.0 / 3.0 * wc.e_star * std::sqrt(r_min), m_min});
    }
  }
  const double reference = 1e-3 * r_min;
  double delta = reference;
  const Impact* governing = &impacts[0];
  for (const auto& im : impacts)
  {
    if (v_impact > 0)
    {
      const double d = hertz_max_overlap(im.k_hz, im.mass, v_impact);
      if (d > delta)
        delta = d;
      if (hertz_contact_duration(im.k_hz, im.mass, v_impact) <
          hertz_contact_duration(governing->k_hz, governing->mass, v_impact))
        governing = &im;
    }
  }
  out.critical = critical_time_step(delta);
  why << "Hertz, lightest pair or particle on a wall at overlap " << delta << " m";
  if (v_impact > 0)
    why << " (largest overlap of an impact at " << v_impact << " m/s)";
  why << ", or the current contacts";
  out.critical_reason = why.str();
  out.dt = safety * out.critical;
  std::ostringstream s;
  s << "Time step safety factor " << safety << " times the critical step " << out.critical
    << " s (eqs. 2.12-2.13, " << out.critical_reason << ")";
  if (v_impact > 0)
  {
    out.contact_duration =
        hertz_contact_duration(governing->k_hz, governing->mass, v_impact);
    const double resolved = out.contact_duration / hertz_steps_per_contact;
    if (resolved < out.dt)
    {
      out.dt = resolved;
      s.str("");
      s << "Hertz contact duration " << out.contact_duration << " s of "
        << governing->what << " at " << v_impact << " m/s resolved by "
        << hertz_steps_per_contact << " steps (the safety factor would give "
        << safety * out.critical << " s)";
    }
    else
      s << "; the Hertz contact duration " << out.contact_duration << " s at " << v_impact
        << " m/s is resolved by " << out.contact_duration / out.dt << " steps";
  }
  out.reason = s.str();
  return out;
}

template <int dim>
typename Simulation<dim>::V Simulation<dim>::wall_velocity(unsigned int k,
                                                           const V& p) const
{
  const auto& wl = walls_[k];
  V u = wl.velocity;
  if constexpr (dim == 2)
    u += cross(wl.angular_velocity, p - wl.pivot);
  else
    u += cross(wl.angular_velocity, p - wl.pivot);
  return u;
}

template <int dim>
void Simulation<dim>::move_walls(double h)
{
  for (auto& wl : walls_)
  {
    wl.point += h * wl.velocity;
    wl.pivot += h * wl.velocity;
    const double om = spin_norm(wl.angular_velocity);
    if (om == 0.0)
      continue;
    const double angle = om * h;
    // Rotate point and normal about the pivot (Rodrigues / planar rotation).
    auto rotate = [&](const V& a)
    {
      if constexpr (dim == 2)
      {
        const double c = std::cos(std::copysign(angle, wl.angular_velocity));
        const double s = std::sin(std::copysign(angle, wl.angular_velocity));
        return V{{c * a[0] - s * a[1], s * a[0] + c * a[1]}};
      }
      else
      {
        const Vec<3> k = (1.0 / om) * wl.angular_velocity;
        const double c = std::cos(angle), s = std::sin(angle);
        return c * a + s * cross(k, a) + ((1 - c) * dot(k, a)) * k;
      }
    };
    wl.point = wl.pivot + rotate(wl.point - wl.pivot);
    wl.normal = rotate(wl.normal);
    wl.normal *= 1.0 / norm(wl.normal);
  }
}

template <int dim>
void Simulation<dim>::sort_spatially()
{
  const std::size_t n = x.size();
  if (n == 0)
    return;
  V lo = x[0], hi = x[0];
  double rmax = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = std::min(lo[d], x[i][d]);
      hi[d] = std::max(hi[d], x[i][d]);
    }
    rmax = std::max(rmax, r[i]);
  }
  const double cs = 2 * rmax;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    std::uint64_t k = 0;
    for (int d = dim - 1; d >= 0; --d)
      k = k * 1000003ULL + static_cast<std::uint64_t>((x[i][d] - lo[d]) / cs);
    key[i] = {k, static_cast<std::uint32_t>(i)};
  }
  std::sort(key.begin(), key.end());
  auto permute = [&](auto& a)
  {
    auto b = a;
    for (std::size_t k = 0; k < n; ++k)
      a[k] = b[key[k].second];
  };
  permute(x), permute(v), permute(f), permute(w), permute(torque), permute(rotation),
      permute(r), permute(m), permute(inertia), permute(external_force), permute(fixed);
  if (has_periods)
    permute(image_offset);
  pairs.clear();
  wall_history.clear();
  neighbours_valid = false;
  forces_valid = false;
}

template <int dim>
bool Simulation<dim>::needs_rebuild() const
{
  if (!neighbours_valid || x_at_build.size() != x.size())
    return true;
  const double lim = 0.25 * skin * skin;
  // A particle and a wall each move up to half the skin before a rebuild, so
  // a particle out of a wall's reach at the build cannot touch it before.
  if (walls_.size() != wall_point_at_build.size())
    return true;
  for (std::size_t k = 0; k < walls_.size(); ++k)
    if (!(wall_shift(k) <= 0.5 * skin))
      return true;
  // step() measures the displacements in its drift loop.
  if (displacement_checked)
    return max_displacement2 > lim;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (norm_squared(x[i] - x_at_build[i]) > lim)
      return true;
  return false;
}

template <int dim>
void Simulation<dim>::build_neighbour_list()
{
  const std::size_t n = x.size();
  ++builds;
  if (skin < 0)
    // Half the smallest radius: a list lasts about 30 steps of a dense
    // packing at the default step (0.3 gave 17 and spent 16 % of the 3D run
    // in the build); the extra pairs apart cost little in the force loop.
    skin = 0.5 * (n ? *std::min_element(r.begin(), r.end()) : 0.0);
  PairList<dim>& old = old_pairs; // reused buffers: no page faults per build
  old.swap(pairs);
  pairs.clear();
  x_at_build = x;
  max_displacement2 = 0.0;
  if (n == 0)
  {
    build_wall_list(V{}, V{});
    return;
  }
  V lo = x[0], hi = x[0];
  double rmax = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    for (int d = 0; d < dim; ++d)
    {
      if (!std::isfinite(x[i][d]))
        throw InstabilityError("particle " + std::to_string(i) +
                               " has a non-finite position: the run became unstable");
      lo[d] = std::min(lo[d], x[i][d]);
      hi[d] = std::max(hi[d], x[i][d]);
    }
    rmax = std::max(rmax, r[i]);
  }
  double cs = 2 * rmax + skin;
  std::array<long, 3> nc{1, 1, 1};
  for (;;)
  {
    double total = 1;
    for (int d = 0; d < dim; ++d)
    {
      nc[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / cs) + 1);
      total *= nc[d];
    }
    if (total <= 8.0 * n + 64)
      break;
    cs *= 2; // sparse or runaway particles: coarser cells keep memory linear in N
  }
  const long n_cells = nc[0] * nc[1] * nc[2];
  cell_of.resize(n);
  items.resize(n);
  cell_xr.resize(n);
  start.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    long c = 0;
    for (int d = dim - 1; d >= 0; --d)
      c = c * nc[d] + std::min(nc[d] - 1, static_cast<long>((x[i][d] - lo[d]) / cs));
    cell_of[i] = c;
    ++start[c + 1];
  }
  for (long c = 0; c < n_cells; ++c)
    start[c + 1] += start[c];
  fill.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::uint32_t k = fill[cell_of[i]]++;
    items[k] = static_cast<std::uint32_t>(i);
    // Positions and radii in cell order: the candidate tests below read
    // each cell's particles from one contiguous block.
    for (int d = 0; d < dim; ++d)
      cell_xr[k][d] = x[i][d];
    cell_xr[k][dim] = r[i];
  }
  // A compacting packing gains pairs at every build: with a quarter of
  // headroom the two alternating lists stop reallocating (fresh pages cost
  // page faults at every build).
  const std::size_t expected = old.size() + n;
  if (pairs.j.capacity() < expected)
  {
    const std::size_t capacity = expected + expected / 4;
    pairs.j.reserve(capacity);
    pairs.history.reserve(capacity);
    pairs.force.reserve(capacity);
    pairs.normal_force.reserve(capacity);
  }
  pairs.row_start.resize(n + 1);
  pairs.row_start[0] = 0;
  const std::size_t old_rows = old.rows();
  std::vector<std::uint32_t>& cand = candidates;
  for (std::size_t i = 0; i < n; ++i)
  {
    std::size_t n_cand = 0;
    long ci = cell_of[i];
    std::array<long, 3> idx{0, 0, 0};
    for (int d = 0; d < dim; ++d)
    {
      idx[d] = ci % nc[d];
      ci /= nc[d];
    }
    const V xi = x[i];
    const double ri_skin = r[i] + skin;
    const long z0 = dim == 3 ? -1 : 0, z1 = dim == 3 ? 1 : 0;
    for (long dz = z0; dz <= z1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
      {
        const long cy = idx[1] + dy, cz = idx[2] + dz;
        if (cy < 0 || cz < 0 || cy >= nc[1] || cz >= nc[2])
          continue;
        // The three cells along x of a row are contiguous in the cell order.
        const long cx0 = std::max(0L, idx[0] - 1), cx1 = std::min(nc[0] - 1, idx[0] + 1);
        const long row = (cz * nc[1] + cy) * nc[0];
        const std::uint32_t k0 = start[row + cx0], k1 = start[row + cx1 + 1];
        if (cand.size() < n_cand + (k1 - k0))
          cand.resize(2 * (n_cand + (k1 - k0)));
        for (std::uint32_t k = k0; k < k1; ++k)
        {
          // Branch-free: keep j > i within reach.
          const std::uint32_t j = items[k];
          const auto& q = cell_xr[k];
          double dist2 = 0;
          for (int d = 0; d < dim; ++d)
            dist2 += (xi[d] - q[d]) * (xi[d] - q[d]);
          const double reach = ri_skin + q[dim];
          cand[n_cand] = j;
          n_cand += (j > i) & (dist2 < reach * reach);
        }
      }
    // Ascending j (short rows: insertion sort), then carry the histories
    // over from the old row of i, which is sorted the same way.
    for (std::size_t a = 1; a < n_cand; ++a)
    {
      const std::uint32_t v = cand[a];
      std::size_t b = a;
      for (; b > 0 && cand[b - 1] > v; --b)
        cand[b] = cand[b - 1];
      cand[b] = v;
    }
    std::size_t o = i < old_rows ? old.row_start[i] : 0;
    const std::size_t oe = i < old_rows ? old.row_start[i + 1] : 0;
    for (std::size_t c = 0; c < n_cand; ++c)
    {
      const std::uint32_t j = cand[c];
      while (o < oe && old.j[o] < j)
        ++o;
      pairs.j.push_back(j);
      if (o < oe && old.j[o] == j)
      {
        pairs.history.push_back(old.history[o]);
        pairs.force.push_back(old.force[o]);
        pairs.normal_force.push_back(old.normal_force[o]);
      }
      else
      {
        pairs.history.push_back(ContactHistory<dim>{});
        pairs.force.push_back(V{});
        pairs.normal_force.push_back(0.0);
      }
    }
    pairs.row_start[i + 1] = static_cast<std::uint32_t>(pairs.j.size());
  }
  build_wall_list(lo, hi);
  neighbours_valid = true;
}

template <int dim>
void Simulation<dim>::set_periodic(int axis, double lo, double hi)
{
  if (axis < 0 || axis >= dim || !(hi > lo))
    throw std::invalid_argument("set_periodic: an axis of the dimension and hi > lo");
  period_lo[axis] = lo;
  period_length[axis] = hi - lo;
  has_periods = true;
  image_offset.resize(x.size());
  neighbours_valid = false;
  forces_valid = false;
}

template <int dim>
void Simulation<dim>::wrap_positions()
{
  image_offset.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    for (int a = 0; a < dim; ++a)
    {
      const double L = period_length[a];
      if (!(L > 0))
        continue;
      const double k = std::floor((x[i][a] - period_lo[a]) / L);
      if (k != 0)
      {
        x[i][a] -= k * L;
        image_offset[i][a] += k * L;
      }
    }
}

template <int dim>
void Simulation<dim>::build_periodic_neighbour_list()
{
  const std::size_t n = x.size();
  ++builds;
  if (skin < 0)
    skin = 0.5 * (n ? *std::min_element(r.begin(), r.end()) : 0.0);
  PairList<dim>& old = old_pairs;
  old.swap(pairs);
  pairs.clear();
  wrap_positions();
  x_at_build = x;
  max_displacement2 = 0.0;
  if (n == 0)
  {
    build_wall_list(V{}, V{});
    return;
  }
  V lo = x[0], hi = x[0];
  double rmax = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    for (int d = 0; d < dim; ++d)
    {
      if (!std::isfinite(x[i][d]))
        throw InstabilityError("particle " + std::to_string(i) +
                               " has a non-finite position: the run became unstable");
      lo[d] = std::min(lo[d], x[i][d]);
      hi[d] = std::max(hi[d], x[i][d]);
    }
    rmax = std::max(rmax, r[i]);
  }
  const double reach = 2 * rmax + skin;
  // Cells: a period holds a whole number of them, each at least the reach.
  // The nearest image is the only one within reach where the period is at
  // least twice the reach (periods of one or two cells visit each cell once).
  std::array<long, 3> nc{{1, 1, 1}};
  std::array<double, 3> cs{{1, 1, 1}}, c0{{0, 0, 0}};
  for (int d = 0; d < dim; ++d)
  {
    if (period_length[d] > 0)
    {
      if (period_length[d] < 2 * reach)
        throw InstabilityError(
            "the period along axis " + std::to_string(d) + " (" +
            std::to_string(period_length[d]) +
            " m) is shorter than twice the neighbour reach 2 r_max + skin = " +
            std::to_string(reach) + " m: make the periodic sample wider");
      nc[d] = std::max(1L, static_cast<long>(period_length[d] / reach));
      nc[d] = std::min<long>(nc[d], static_cast<long>(2 * std::cbrt(8.0 * n)) + 3);
      cs[d] = period_length[d] / nc[d];
      c0[d] = period_lo[d];
      lo[d] = period_lo[d];
      hi[d] = period_lo[d] + period_length[d];
    }
    else
    {
      nc[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / reach) + 1);
      cs[d] = reach;
      c0[d] = lo[d];
    }
  }
  while (static_cast<double>(nc[0]) * nc[1] * nc[2] > 8.0 * n + 64)
  {
    // Sparse or runaway particles: coarser cells along the open axes.
    bool coarsened = false;
    for (int d = 0; d < dim; ++d)
      if (!(period_length[d] > 0) && nc[d] > 1)
      {
        cs[d] *= 2;
        nc[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / cs[d]) + 1);
        coarsened = true;
      }
    if (!coarsened)
      break;
  }
  const long n_cells = nc[0] * nc[1] * nc[2];
  cell_of.resize(n);
  items.resize(n);
  start.assign(n_cells + 1, 0);
  std::vector<std::array<long, 3>> idx(n, std::array<long, 3>{{0, 0, 0}});
  for (std::size_t i = 0; i < n; ++i)
  {
    long c = 0;
    for (int d = dim - 1; d >= 0; --d)
    {
      idx[i][d] = std::clamp(static_cast<long>((x[i][d] - c0[d]) / cs[d]), 0L, nc[d] - 1);
      c = c * nc[d] + idx[i][d];
    }
    cell_of[i] = c;
    ++start[c + 1];
  }
  for (long c = 0; c < n_cells; ++c)
    start[c + 1] += start[c];
  fill.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  pairs.row_start.resize(n + 1);
  pairs.row_start[0] = 0;
  const std::size_t old_rows = old.rows();
  struct Candidate
  {
    std::uint32_t j;
    V shift;
  };
  std::vector<Candidate> cand;
  for (std::size_t i = 0; i < n; ++i)
  {
    cand.clear();
    const V xi = x[i];
    const double ri_skin = r[i] + skin;
    // The cells around i, each once (a period of one or two cells wraps
    // several offsets onto the same cell).
    std::array<long, 27> around{};
    int n_around = 0;
    const long z0 = dim == 3 ? -1 : 0, z1 = dim == 3 ? 1 : 0;
    for (long dz = z0; dz <= z1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx)
        {
          std::array<long, 3> c{{idx[i][0] + dx, idx[i][1] + dy, idx[i][2] + dz}};
          bool inside = true;
          for (int d = 0; d < dim; ++d)
          {
            if (period_length[d] > 0)
              c[d] = (c[d] + nc[d]) % nc[d];
            else if (c[d] < 0 || c[d] >= nc[d])
              inside = false;
          }
          if (!inside)
            continue;
          const long cell = (c[2] * nc[1] + c[1]) * nc[0] + c[0];
          if (std::find(around.begin(), around.begin() + n_around, cell) ==
              around.begin() + n_around)
            around[n_around++] = cell;
        }
    for (int q = 0; q < n_around; ++q)
    {
      const long cell = around[q];
      for (std::uint32_t k = start[cell]; k < start[cell + 1]; ++k)
      {
        const std::uint32_t j = items[k];
        if (j <= i)
          continue;
        const V raw = xi - x[j];
        V d = raw;
        for (int a = 0; a < dim; ++a)
          if (period_length[a] > 0)
            d[a] -= period_length[a] * std::round(d[a] / period_length[a]);
        const double reach_ij = ri_skin + r[j];
        if (norm_squared(d) < reach_ij * reach_ij)
          cand.push_back({j, d - raw});
      }
    }
    std::sort(cand.begin(), cand.end(),
              [](const Candidate& a, const Candidate& b) { return a.j < b.j; });
    std::size_t o = i < old_rows ? old.row_start[i] : 0;
    const std::size_t oe = i < old_rows ? old.row_start[i + 1] : 0;
    for (const auto& cd : cand)
    {
      while (o < oe && old.j[o] < cd.j)
        ++o;
      pairs.j.push_back(cd.j);
      pairs.shift.push_back(cd.shift);
      if (o < oe && old.j[o] == cd.j)
      {
        pairs.history.push_back(old.history[o]);
        pairs.force.push_back(old.force[o]);
        pairs.normal_force.push_back(old.normal_force[o]);
      }
      else
      {
        pairs.history.push_back(ContactHistory<dim>{});
        pairs.force.push_back(V{});
        pairs.normal_force.push_back(0.0);
      }
    }
    pairs.row_start[i + 1] = static_cast<std::uint32_t>(pairs.j.size());
  }
  build_wall_list(lo, hi);
  neighbours_valid = true;
}

template <int dim>
void Simulation<dim>::build_wall_list(const V& lo, const V& hi)
{
  const std::size_t n = x.size(), nw = walls_.size();
  wall_near.clear();
  wall_point_at_build.resize(nw);
  wall_normal_at_build.resize(nw);
  for (std::size_t k = 0; k < nw; ++k)
  {
    wall_point_at_build[k] = walls_[k].point;
    wall_normal_at_build[k] = walls_[k].normal;
  }
  // The particles stay within half a skin of the box of their positions at
  // the build: wall_shift() bounds a wall's motion over that region.
  box_centre_at_build = 0.5 * (lo + hi);
  box_radius_at_build = 0.5 * norm(hi - lo) + 0.5 * skin;
  const bool histories = wall_history.size() == n * nw;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < nw; ++k)
    {
      const double dist = dot(x[i] - walls_[k].point, walls_[k].normal);
      if (dist < r[i] + skin)
        wall_near.push_back(
            {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(k)});
      else if (histories && wall_normal_force[i * nw + k] != 0.0)
      {
        // Out of reach until the next build: close the contact now.
        wall_history[i * nw + k] = ContactHistory<dim>{};
        wall_normal_force[i * nw + k] = 0.0;
      }
    }
}

template <int dim>
double Simulation<dim>::wall_shift(std::size_t k) const
{
  // Largest change of the signed distance to wall k of a point within
  // box_radius_at_build of box_centre_at_build since the build: the offset
  // at the centre plus the tilt of the normal over that radius.
  const Wall<dim>& wl = walls_[k];
  const V& c = box_centre_at_build;
  const double offset = dot(c - wl.point, wl.normal) -
                        dot(c - wall_point_at_build[k], wall_normal_at_build[k]);
  return std::abs(offset) +
         box_radius_at_build * norm(wl.normal - wall_normal_at_build[k]);
}

template <int dim>
std::string Simulation<dim>::simd_description() const
{
  if (!simd_on)
    return "off (scalar kernels)";
  const int lanes = contact_batch_lanes();
  std::string s = lanes == 4 ? "AVX2, 4 doubles: " : "SSE2, 2 doubles: ";
  if constexpr (dim == 3)
    s += lanes == 4 ? "contacts and kicks" : "contacts";
  else
    s += lanes == 4 ? "kicks" : "none in 2D";
  return s;
}

template <int dim>
void Simulation<dim>::compute_forces()
{
  displacement_checked = false;
  evaluate_forces(0.0);
}

template <int dim>
void Simulation<dim>::flush_batch(const ContactBatchConstants& c, ContactBatch& b,
                                  std::vector<V>& tf, std::vector<S>& tt,
                                  double* wall_sums)
{
  if constexpr (dim == 3)
  {
    evaluate_contact_batch(c, b);
    // In the order of the list, as the scalar loops add them.
    if (b.walls)
      for (int e = 0; e < b.n; ++e)
      {
        const std::uint32_t i = b.i[e], k = b.j[e];
        const std::size_t hk = std::size_t{i} * walls_.size() + k;
        const V force{{{b.fx[e], b.fy[e], b.fz[e]}}};
        wall_history[hk].tangential = V{{{b.hx[e], b.hy[e], b.hz[e]}}};
        wall_history[hk].tangential_stiffness = b.kto[e];
        wall_contact_force[hk] = force;
        wall_normal_force[hk] = b.fn[e] == 0.0 ? 1e-300 : b.fn[e];
        tf[i] += force;
        tt[i] += S{{{b.tix[e], b.tiy[e], b.tiz[e]}}};
        double* a = wall_sums + k * (dim + 3);
        for (int dd = 0; dd < dim; ++dd)
          a[dd] -= force[dd];
        a[dim] += b.k[e];
        a[dim + 1] += 1.0;
        a[dim + 2] += b.bn[e];
      }
    else
      for (int e = 0; e < b.n; ++e)
      {
        const std::uint32_t k = b.pair[e], i = b.i[e], j = b.j[e];
        const V force{{{b.fx[e], b.fy[e], b.fz[e]}}};
        pairs.history[k].tangential = V{{{b.hx[e], b.hy[e], b.hz[e]}}};
        pairs.history[k].tangential_stiffness = b.kto[e];
        pairs.force[k] = force;
        pairs.normal_force[k] = b.fn[e] == 0.0 ? 1e-300 : b.fn[e];
        tf[i] += force;
        tf[j] -= force;
        tt[i] += S{{{b.tix[e], b.tiy[e], b.tiz[e]}}};
        tt[j] += S{{{b.tjx[e], b.tjy[e], b.tjz[e]}}};
      }
  }
  b.n = 0;
  b.walls = false;
}

template <int dim>
void Simulation<dim>::evaluate_forces(const double h)
{
  // One force loop per normal model: the composition is fixed over an
  // evaluation, so the kernel is resolved at compile time.
  const ContactModel model = ContactModel::compose(contact, dim);
  if (model.normal == NormalLaw::hertz)
    force_loop<contact_kernels::HertzNormal>(h, model);
  else
    force_loop<contact_kernels::LinearNormal>(h, model);
}

template <int dim>
template <class Normal>
void Simulation<dim>::force_loop(const double h, const ContactModel& model)
{
  const std::size_t n = x.size();
  const std::size_t nw = walls_.size();
  if (!neighbours_valid || needs_rebuild())
  {
    if (has_periods)
      build_periodic_neighbour_list();
    else
      build_neighbour_list();
  }
  displacement_checked = false;
  if (wall_history.size() != n * nw)
  {
    wall_history.assign(n * nw, ContactHistory<dim>{});
    wall_contact_force.assign(n * nw, V{});
    wall_normal_force.assign(n * nw, 0.0);
  }
  const NormalCoefficients& pc = model.particle_pair;
  const NormalCoefficients& wc = model.particle_wall;
  const unsigned int nt = n >= parallel_threshold ? threads() : 1;
  // One thread sums straight into f and torque (the same order of additions
  // as one per-thread buffer, without its copy).
  const bool direct = nt == 1;
  if (!direct && thread_f.size() != nt)
  {
    thread_f.assign(nt, {});
    thread_t.assign(nt, {});
  }
  wall_acc.resize(nt);
  for (auto& a : wall_acc)
    a.assign(nw * (dim + 3), 0.0);
  const ContactParameters& p = contact;
  const bool hertz = pc.law == NormalLaw::hertz;
  const bool damped = pc.zeta > 0;
  const bool incremental = model.tangential == TangentialModel::incremental;
  const bool rolling = model.rolling != ResistanceModel::none;
  const bool torsion = model.torsion != ResistanceModel::none;
  const bool rotational = rolling || torsion;
  // 3D particle-particle and particle-wall contacts without rolling or
  // torsion resistance go through the SIMD batches of contact_batch.h (the
  // same results, bit for bit).
  const bool have_rows = pairs.rows() == n;
  const bool batched = dim == 3 && simd_on && !rotational && have_rows;
  ContactBatchConstants bc, wbc;
  if (batched)
  {
    bc.hertz = hertz;
    bc.damped = damped;
    bc.tangential = p.tangential_stiffness_ratio > 0.0;
    bc.tangential_damping = p.tangential_damping;
    bc.incremental = incremental;
    bc.k_lin = pc.k_lin;
    bc.hertz_prefactor = 4.0 / 3.0 * pc.e_star;
    bc.two_zeta = 2.0 * pc.zeta;
    bc.stiffness_ratio = p.tangential_stiffness_ratio;
    bc.friction = p.friction;
    bc.dt = h;
    bc.half_dt = 0.5 * h;
    // Particle-wall contacts: the same spring, the walls' normal law and friction.
    wbc = bc;
    wbc.hertz = wc.law == NormalLaw::hertz;
    wbc.damped = wc.zeta > 0;
    wbc.k_lin = wc.k_lin;
    wbc.hertz_prefactor = 4.0 / 3.0 * wc.e_star;
    wbc.two_zeta = 2.0 * wc.zeta;
    wbc.friction = p.wall_friction;
    if (batches.size() < nt)
      batches.resize(nt);
  }
  const std::uint32_t* row_start = pairs.row_start.data();
  const std::uint32_t* pair_j = pairs.j.data();
  ContactHistory<dim>* pair_history = pairs.history.data();
  V* pair_force = pairs.force.data();
  double* pair_normal = pairs.normal_force.data();
  const V* pair_shift = has_periods ? pairs.shift.data() : nullptr;

#pragma omp parallel num_threads(nt)
  {
#ifdef _OPENMP
    const unsigned int tid = static_cast<unsigned int>(omp_get_thread_num());
#else
    const unsigned int tid = 0;
#endif
    std::vector<V>& tf = direct ? f : thread_f[tid];
    std::vector<S>& tt = direct ? torque : thread_t[tid];
    tf.assign(n, V{});
    tt.assign(n, S{});
    if (have_rows)
    {
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i)
      {
        const std::uint32_t k0 = row_start[i], k1 = row_start[i + 1];
        if (k0 == k1)
          continue;
        // Particle i stays in registers over its row.
        const V xi = x[i], vi = v[i];
        const S wi = w[i];
        const double ri = r[i], mi = m[i];
        for (std::uint32_t k = k0; k < k1; ++k)
        {
          const std::uint32_t j = pair_j[k];
          V d = xi - x[j];
          if (pair_shift)
            d += pair_shift[k];
          const double dist2 = norm_squared(d);
          const double rs = ri + r[j];
          if (dist2 >= rs * rs)
          {
            // Reset only a contact that just opened: most pairs of the list
            // are apart, and rewriting their history every step costs memory
            // traffic.
            if (pair_normal[k] != 0.0)
            {
              pair_history[k] = ContactHistory<dim>{};
              pair_normal[k] = 0.0;
              pair_force[k] = V{};
            }
            continue;
          }
          if constexpr (dim == 3)
            if (batched)
            {
              ContactBatch& b = batches[tid];
              const int e = b.n++;
              b.pair[e] = k, b.i[e] = static_cast<std::uint32_t>(i), b.j[e] = j;
              b.dx[e] = d[0], b.dy[e] = d[1], b.dz[e] = d[2];
              b.dist2[e] = dist2, b.rs[e] = rs, b.ri[e] = ri, b.rj[e] = r[j];
              b.mi[e] = mi, b.mj[e] = m[j];
              const V vr = vi - v[j];
              b.vx[e] = vr[0], b.vy[e] = vr[1], b.vz[e] = vr[2];
              b.wix[e] = wi[0], b.wiy[e] = wi[1], b.wiz[e] = wi[2];
              const S& wj = w[j];
              b.wjx[e] = wj[0], b.wjy[e] = wj[1], b.wjz[e] = wj[2];
              const V& ht = pair_history[k].tangential;
              b.hx[e] = ht[0], b.hy[e] = ht[1], b.hz[e] = ht[2];
              b.kto[e] = pair_history[k].tangential_stiffness;
              if (b.n == ContactBatch::capacity)
                flush_batch(bc, b, tf, tt, nullptr);
              continue;
            }
          const double dist = std::sqrt(dist2);
          const V nrm = (1.0 / dist) * d;
          const double delta = rs - dist;
          const double ai = ri - 0.5 * delta, aj = r[j] - 0.5 * delta;
          const V vij = vi - v[j] + ai * cross(nrm, wi) + aj * cross(nrm, w[j]);
          // Reduced radius, mass and lever only where the law uses them.
          const double a_red = rotational ? ai * aj / (ai + aj) : 0.0;
          const double m_eff = damped ? mi * m[j] / (mi + m[j]) : 0.0;
          const double r_eff = hertz ? ri * r[j] / rs : 0.0;
          const auto res = contact_kernels::contact_kernel<dim, Normal>(
              p, pc, incremental, rolling, torsion, nrm, delta, vij, wi, w[j], ai, aj,
              a_red, m_eff, r_eff, p.friction, pair_history[k], h);
          pair_force[k] = res.force;
          pair_normal[k] = res.normal_force == 0.0 ? 1e-300 : res.normal_force;
          // Summed into the buffers pair by pair, in the order of the list:
          // the same additions as a list sorted by (i, j).
          tf[i] += res.force;
          tf[j] -= res.force;
          tt[i] += res.torque_i;
          tt[j] += res.torque_j;
        }
      }
    }
    if constexpr (dim == 3)
    {
      if (batched && batches[tid].n > 0)
        flush_batch(bc, batches[tid], tf, tt, nullptr);
    }
    // Wall contacts: the particles that were within reach of a wall at the
    // list build (see wall_within_reach), in the order particle, wall.
    if (nw > 0)
    {
      std::vector<double>& acc = wall_acc[tid];
      const std::size_t n_near = wall_near.size();
#pragma omp for schedule(static)
      for (std::size_t e = 0; e < n_near; ++e)
      {
        const std::uint32_t i = wall_near[e].i, k = wall_near[e].k;
        const Wall<dim>& wl = walls_[k];
        const std::size_t hk = i * nw + k;
        const double dist = wl.active ? dot(x[i] - wl.point, wl.normal) : 1e300;
        const double delta = r[i] - dist;
        if (delta <= 0)
        {
          if (wall_normal_force[hk] != 0.0)
          {
            wall_history[hk] = ContactHistory<dim>{};
            wall_normal_force[hk] = 0.0;
          }
          continue;
        }
        const V& nrm = wl.normal;
        const double ai = r[i] - delta;
        const V cp = x[i] - ai * nrm;
        const V vij = v[i] - wall_velocity(k, cp) + ai * cross(nrm, w[i]);
        if constexpr (dim == 3)
          if (batched)
          {
            ContactBatch& b = batches[tid];
            b.walls = true;
            const int e = b.n++;
            b.pair[e] = 0, b.i[e] = i, b.j[e] = k;
            b.dx[e] = nrm[0], b.dy[e] = nrm[1], b.dz[e] = nrm[2];
            b.delta[e] = delta, b.ai[e] = ai, b.mi[e] = m[i], b.ri[e] = r[i];
            b.vx[e] = vij[0], b.vy[e] = vij[1], b.vz[e] = vij[2];
            b.wix[e] = w[i][0], b.wiy[e] = w[i][1], b.wiz[e] = w[i][2];
            const S& ww = wl.angular_velocity;
            b.wjx[e] = ww[0], b.wjy[e] = ww[1], b.wjz[e] = ww[2];
            const V& ht = wall_history[hk].tangential;
            b.hx[e] = ht[0], b.hy[e] = ht[1], b.hz[e] = ht[2];
            b.kto[e] = wall_history[hk].tangential_stiffness;
            if (b.n == ContactBatch::capacity)
              flush_batch(wbc, b, tf, tt, acc.data());
            continue;
          }
        const auto res = contact_kernels::contact_kernel<dim, Normal>(
            p, wc, incremental, rolling, torsion, nrm, delta, vij, w[i],
            wl.angular_velocity, ai, 0.0, ai, m[i], r[i], p.wall_friction,
            wall_history[hk], h);
        wall_contact_force[hk] = res.force;
        wall_normal_force[hk] = res.normal_force == 0.0 ? 1e-300 : res.normal_force;
        tf[i] += res.force;
        tt[i] += res.torque_i;
        double* a = &acc[k * (dim + 3)];
        for (int dd = 0; dd < dim; ++dd)
          a[dd] -= res.force[dd];
        a[dim] += res.stiffness;
        a[dim + 1] += 1.0;
        a[dim + 2] += res.damping;
      }
    }
    if (batched)
    {
      if constexpr (dim == 3)
        if (batches[tid].n > 0)
          flush_batch(wbc, batches[tid], tf, tt, wall_acc[tid].data());
          // The reduction below reads every thread's buffers (batched is the
          // same on all threads; without batches the wall loop's barrier does).
#pragma omp barrier
    }
    // Reduce the per-thread buffers and add body and external forces.
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
    {
      V fi = external_force[i] + m[i] * gravity;
      S ti{};
      if (direct)
      {
        fi += f[i];
        ti += torque[i];
      }
      else
        for (unsigned int t = 0; t < nt; ++t)
        {
          fi += thread_f[t][i];
          ti += thread_t[t][i];
        }
      f[i] = fi;
      torque[i] = ti;
    }
  }
  for (std::size_t k = 0; k < nw; ++k)
  {
    Wall<dim>& wl = walls_[k];
    wl.force = V{};
    wl.stiffness = 0;
    wl.damping = 0;
    wl.n_contacts = 0;
    for (unsigned int t = 0; t < nt; ++t)
    {
      const double* a = &wall_acc[t][k * (dim + 3)];
      for (int dd = 0; dd < dim; ++dd)
        wl.force[dd] += a[dd];
      wl.stiffness += a[dim];
      wl.n_contacts += static_cast<unsigned int>(a[dim + 1]);
      wl.damping += a[dim + 2];
    }
  }
}

template <int dim>
void Simulation<dim>::check_state() const
{
  const double r_min = *std::min_element(r.begin(), r.end());
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    bool bad = false;
    for (int d = 0; d < dim; ++d)
      bad = bad || !std::isfinite(x[i][d]) || !std::isfinite(v[i][d]);
    bad = bad || !std::isfinite(spin_dot(w[i], w[i]));
    if (bad)
    {
      std::ostringstream s;
      s << "particle " << i << " has a non-finite position, velocity or spin at step "
        << step_count << " (t = " << time
        << " s): the run is unstable; reduce the time step safety factor";
      throw InstabilityError(s.str());
    }
    if (norm(v[i]) * dt > 0.5 * r_min)
    {
      std::ostringstream s;
      s << "particle " << i
        << " moves more than half the smallest radius in one step at step " << step_count
        << " (|v| = " << norm(v[i])
        << " m/s): the time step is unstable for this loading";
      throw InstabilityError(s.str());
    }
    if (has_limits)
      for (int d = 0; d < dim; ++d)
        if (x[i][d] < limit_lo[d] || x[i][d] > limit_hi[d])
        {
          std::ostringstream s;
          s << "particle " << i << " left the domain at step " << step_count << " (x["
            << d << "] = " << x[i][d] << " m): particles are lost";
          throw InstabilityError(s.str());
        }
  }
}

template <int dim>
void Simulation<dim>::step(unsigned int n_steps)
{
  bool end_hooks = false;
  for (const auto& fx : fix_list)
    end_hooks = end_hooks || fx->wants_end_of_step();
  for (unsigned int s = 0; s < n_steps; ++s)
  {
    for (const auto& fx : fix_list)
      fx->initial_integrate(*this);
    const std::size_t n = x.size();
    if (!forces_valid || f.size() != n)
    {
      // A fix changed what the forces depend on: close the last step with
      // its own forces first.
      finish_step();
      evaluate_forces(0.0);
    }
    forces_valid = true;
    const unsigned int nt = n >= parallel_threshold ? threads() : 1;
    // Velocity Verlet: half kick, drift, forces, half kick. The closing half
    // kick of a step is done at the start of the next one (one pass).
    const bool close_previous = half_kick_pending;
    const double alpha = contact.local_damping;
    const bool track = x_at_build.size() == n;
    double disp2 = 0;
    auto scalar = [&](std::size_t i)
    {
      if (!fixed[i])
      {
        if (close_previous)
          kick_one<dim>(v[i], w[i], f[i], torque[i], m[i], inertia[i], alpha, 0.5 * dt);
        kick_one<dim>(v[i], w[i], f[i], torque[i], m[i], inertia[i], alpha, 0.5 * dt);
      }
      x[i] += dt * v[i]; // fixed particles keep their prescribed velocity
      rotation[i] += dt * w[i];
    };
#ifdef COSSERAT_DEM_HAVE_LANES4
    // The particle arrays as flat doubles: Vec<dim> is dim doubles, no padding.
    static_assert(sizeof(V) == dim * sizeof(double) && sizeof(S) % sizeof(double) == 0);
    const bool lanes4 = n > 0 && simd_on && contact_batch_lanes() == 4;
#else
    const bool lanes4 = false;
#endif
    KickDriftArguments args{};
    if (lanes4)
    {
      args.v = v.data()->c.data(), args.x = x.data()->c.data();
      args.f = f.data()->c.data();
      if constexpr (dim == 2)
        args.w = w.data(), args.rotation = rotation.data(), args.torque = torque.data();
      else
        args.w = w.data()->c.data(), args.rotation = rotation.data()->c.data(),
        args.torque = torque.data()->c.data();
      args.m = m.data(), args.inertia = inertia.data();
      args.alpha = alpha, args.half_dt = 0.5 * dt, args.dt = dt;
      args.close_previous = close_previous;
    }
    constexpr std::size_t chunk = 256;
    const std::size_t n_chunks = (n + chunk - 1) / chunk;
#pragma omp parallel for schedule(static) num_threads(nt) reduction(max : disp2)
    for (std::size_t c = 0; c < n_chunks; ++c)
    {
      const std::size_t begin = c * chunk, end = std::min(n, begin + chunk);
      std::size_t i = begin;
      if (lanes4)
        while (i < end)
        {
          // Runs of whole blocks of 4 free particles go to the AVX2 lanes.
          std::size_t q = i;
          while (q + 4 <= end && !(fixed[q] | fixed[q + 1] | fixed[q + 2] | fixed[q + 3]))
            q += 4;
          if (q > i)
          {
#ifdef COSSERAT_DEM_HAVE_LANES4
            if constexpr (dim == 2)
              kick_drift_lanes4_2d(args, i, q - i);
            else
              kick_drift_lanes4_3d(args, i, q - i);
#endif
            i = q;
          }
          if (i < end)
            scalar(i++);
        }
      for (; i < end; ++i)
        scalar(i);
      // The largest displacement since the list build, for needs_rebuild().
      if (track)
        for (std::size_t k = begin; k < end; ++k)
          disp2 = std::max(disp2, norm_squared(x[k] - x_at_build[k]));
    }
    max_displacement2 = disp2;
    displacement_checked = track;
    half_kick_pending = true;
    move_walls(dt);
    evaluate_forces(dt);
    time += dt;
    ++step_count;
    for (const auto& fx : fix_list)
      fx->post_force(*this);
    if ((step_count & 63) == 0)
      check_state();
    if (end_hooks)
    {
      finish_step();
      for (const auto& fx : fix_list)
        fx->end_of_step(*this);
    }
  }
  finish_step();
}

template <int dim>
void Simulation<dim>::add_fix(std::shared_ptr<Fix<dim>> fx)
{
  if (!fx)
    throw std::invalid_argument("add_fix: no fix");
  fix_list.push_back(std::move(fx));
}

template <int dim>
std::size_t Simulation<dim>::remove_fix(const std::string& name)
{
  const std::size_t before = fix_list.size();
  fix_list.erase(std::remove_if(fix_list.begin(), fix_list.end(),
                                [&](const auto& fx) { return fx->name() == name; }),
                 fix_list.end());
  return before - fix_list.size();
}

template <int dim>
void Simulation<dim>::finish_step()
{
  if (!half_kick_pending)
    return;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!fixed[i])
      kick_one<dim>(v[i], w[i], f[i], torque[i], m[i], inertia[i], contact.local_damping,
                    0.5 * dt);
  half_kick_pending = false;
}

template <int dim>
double Simulation<dim>::kinetic_energy() const
{
  double e = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    e += 0.5 * m[i] * norm_squared(v[i]) + 0.5 * inertia[i] * spin_dot(w[i], w[i]);
  return e;
}

template <int dim>
double Simulation<dim>::gravitational_energy() const
{
  double e = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    e -= m[i] * dot(gravity, x[i]);
  return e;
}

template <int dim>
double Simulation<dim>::elastic_energy() const
{
  double e = 0;
  const NormalCoefficients pc = particle_contact_coefficients(contact),
                           wc = wall_contact_coefficients(contact);
  auto add = [&](const NormalCoefficients& nc, double delta, double r_eff,
                 const ContactHistory<dim>& h)
  {
    double k, fe;
    contact_kernels::normal_spring(nc, r_eff, delta, k, fe);
    e += contact.normal_law == NormalLaw::linear ? 0.5 * k * delta * delta
                                                 : 0.4 * fe * delta;
    const double kt = contact.tangential_stiffness_ratio * k;
    // The tangential spring of a Hertz contact stiffens with overlap; 1/2 k |s|^2 is the
    // usual estimate.
    e += 0.5 * kt * norm_squared(h.tangential);
    const double kr = contact.rolling_stiffness_ratio * kt;
    if (contact.rolling_friction > 0)
      e += 0.5 * kr * norm_squared(h.rolling);
    if (contact.torsion_friction > 0)
      e += 0.5 * contact.torsion_stiffness_ratio * kt * h.torsion * h.torsion;
  };
  for (std::size_t i = 0; i < pairs.rows(); ++i)
    for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k)
    {
      const std::uint32_t j = pairs.j[k];
      const double rs = r[i] + r[j];
      V d = x[i] - x[j];
      if (!pairs.shift.empty())
        d += pairs.shift[k];
      const double delta = rs - norm(d);
      if (delta > 0)
        add(pc, delta, r[i] * r[j] / rs, pairs.history[k]);
    }
  const std::size_t nw = walls_.size();
  for (std::size_t i = 0; i < x.size() && wall_history.size() == x.size() * nw; ++i)
    for (std::size_t k = 0; k < nw; ++k)
    {
      if (!walls_[k].active)
        continue;
      const double delta = r[i] - dot(x[i] - walls_[k].point, walls_[k].normal);
      if (delta > 0)
        add(wc, delta, r[i], wall_history[i * nw + k]);
    }
  return e;
}

template <int dim>
std::vector<ContactInfo<dim>> Simulation<dim>::contacts() const
{
  std::vector<ContactInfo<dim>> out;
  for (std::size_t i = 0; i < pairs.rows(); ++i)
    for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k)
    {
      if (pairs.normal_force[k] == 0.0)
        continue;
      const std::uint32_t j = pairs.j[k];
      V d = x[i] - x[j];
      if (!pairs.shift.empty())
        d += pairs.shift[k];
      const double dist = norm(d);
      const double rs = r[i] + r[j];
      if (dist >= rs)
        continue;
      const V nrm = (1.0 / dist) * d;
      const double delta = rs - dist;
      ContactInfo<dim> c{static_cast<std::uint32_t>(i),
                         static_cast<int>(j),
                         x[i] - (r[i] - 0.5 * delta) * nrm,
                         nrm,
                         pairs.force[k],
                         pairs.normal_force[k],
                         d};
      out.push_back(c);
    }
  const std::size_t nw = walls_.size();
  if (wall_normal_force.size() == x.size() * nw)
    for (std::size_t i = 0; i < x.size(); ++i)
      for (std::size_t k = 0; k < nw; ++k)
      {
        const std::size_t hk = i * nw + k;
        if (wall_normal_force[hk] == 0.0 || !walls_[k].active)
          continue;
        const double delta = r[i] - dot(x[i] - walls_[k].point, walls_[k].normal);
        if (delta <= 0)
          continue;
        out.push_back({static_cast<std::uint32_t>(i), -static_cast<int>(k) - 1,
                       x[i] - (r[i] - delta) * walls_[k].normal, walls_[k].normal,
                       wall_contact_force[hk], wall_normal_force[hk], V{}});
      }
  return out;
}

template <int dim>
std::size_t Simulation<dim>::n_contacts() const
{
  std::size_t c = 0;
  for (double fn : pairs.normal_force)
    if (fn != 0.0)
      ++c;
  return c;
}

template <int dim>
double Simulation<dim>::mean_contact_force() const
{
  double s = 0;
  std::size_t c = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.normal_force[k] != 0.0)
    {
      s += norm(pairs.force[k]);
      ++c;
    }
  for (std::size_t k = 0; k < wall_normal_force.size(); ++k)
    if (wall_normal_force[k] != 0.0)
    {
      s += norm(wall_contact_force[k]);
      ++c;
    }
  return c ? s / c : 0.0;
}

template <int dim>
double Simulation<dim>::unbalanced_force_ratio() const
{
  const double mc = mean_contact_force();
  if (mc == 0.0 || x.empty())
    return 0.0;
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    s += norm(f[i]);
  return s / x.size() / mc;
}

namespace
{
/// Marks a Simulation state and its layout version.
/// Layout 2: the neighbour list in compressed rows (issue 10, §7); layout 4:
/// the tangential stiffness of the last update in each contact history;
/// layout 5: periodic boundaries (periods, image offsets and shifts).
constexpr std::uint64_t state_magic = 0x434f5353444d5335ULL; // "COSSDMS5"
} // namespace

template <int dim>
std::uint64_t Simulation<dim>::state_format()
{
  return state_magic + (static_cast<std::uint64_t>(dim) << 56);
}

template <int dim>
void Simulation<dim>::save_state(std::ostream& out) const
{
  write_raw(out, state_magic);
  write_raw(out, static_cast<std::int32_t>(dim));
  write_raw(out, x), write_raw(out, v), write_raw(out, f);
  write_raw(out, w), write_raw(out, torque), write_raw(out, rotation);
  write_raw(out, r), write_raw(out, m), write_raw(out, inertia);
  write_raw(out, external_force), write_raw(out, fixed), write_raw(out, walls_);
  write_raw(out, contact);
  write_raw(out, time), write_raw(out, step_count);
  write_raw(out, forces_valid), write_raw(out, half_kick_pending);
  write_raw(out, static_cast<std::uint64_t>(parallel_threshold));
  write_raw(out, dt), write_raw(out, n_threads), write_raw(out, gravity);
  write_raw(out, skin), write_raw(out, neighbours_valid), write_raw(out, builds);
  write_raw(out, pairs.row_start), write_raw(out, pairs.j), write_raw(out, pairs.history);
  write_raw(out, pairs.force), write_raw(out, pairs.normal_force);
  write_raw(out, x_at_build);
  write_raw(out, wall_near), write_raw(out, wall_point_at_build);
  write_raw(out, wall_normal_at_build), write_raw(out, box_centre_at_build);
  write_raw(out, box_radius_at_build);
  write_raw(out, wall_history), write_raw(out, wall_contact_force);
  write_raw(out, wall_normal_force);
  write_raw(out, limit_lo), write_raw(out, limit_hi), write_raw(out, has_limits);
  write_raw(out, period_lo), write_raw(out, period_length), write_raw(out, has_periods);
  write_raw(out, image_offset), write_raw(out, pairs.shift);
  write_raw(out, state_magic);
}

template <int dim>
void Simulation<dim>::load_state(std::istream& in)
{
  std::uint64_t magic = 0;
  std::int32_t d = 0;
  read_raw(in, magic);
  read_raw(in, d);
  if (magic != state_magic || d != dim)
    throw std::runtime_error("not a " + std::to_string(dim) +
                             "D simulation state of this build");
  read_raw(in, x), read_raw(in, v), read_raw(in, f);
  read_raw(in, w), read_raw(in, torque), read_raw(in, rotation);
  read_raw(in, r), read_raw(in, m), read_raw(in, inertia);
  read_raw(in, external_force), read_raw(in, fixed), read_raw(in, walls_);
  read_raw(in, contact);
  read_raw(in, time), read_raw(in, step_count);
  read_raw(in, forces_valid), read_raw(in, half_kick_pending);
  std::uint64_t threshold = 0;
  read_raw(in, threshold);
  parallel_threshold = threshold;
  read_raw(in, dt), read_raw(in, n_threads), read_raw(in, gravity);
  read_raw(in, skin), read_raw(in, neighbours_valid), read_raw(in, builds);
  read_raw(in, pairs.row_start), read_raw(in, pairs.j), read_raw(in, pairs.history);
  read_raw(in, pairs.force), read_raw(in, pairs.normal_force);
  read_raw(in, x_at_build);
  read_raw(in, wall_near), read_raw(in, wall_point_at_build);
  read_raw(in, wall_normal_at_build), read_raw(in, box_centre_at_build);
  read_raw(in, box_radius_at_build);
  read_raw(in, wall_history), read_raw(in, wall_contact_force);
  read_raw(in, wall_normal_force);
  read_raw(in, limit_lo), read_raw(in, limit_hi), read_raw(in, has_limits);
  read_raw(in, period_lo), read_raw(in, period_length), read_raw(in, has_periods);
  read_raw(in, image_offset), read_raw(in, pairs.shift);
  read_raw(in, magic);
  const std::size_t n = x.size();
  if (magic != state_magic || v.size() != n || f.size() != n || w.size() != n ||
      r.size() != n || m.size() != n || fixed.size() != n || rotation.size() != n)
    throw std::runtime_error("the simulation state is damaged");
  const std::size_t np = pairs.j.size();
  bool list_ok = (pairs.row_start.empty() && np == 0) ||
                 (pairs.row_start.size() == n + 1 && pairs.row_start[0] == 0 &&
                  pairs.row_start[n] == np);
  list_ok = list_ok && pairs.history.size() == np && pairs.force.size() == np &&
            pairs.normal_force.size() == np &&
            pairs.shift.size() == (has_periods ? np : 0) &&
            image_offset.size() == (has_periods ? n : 0);
  for (std::size_t k = 0; list_ok && k < np; ++k)
    list_ok = pairs.j[k] < n;
  for (std::size_t i = 0; list_ok && i + 1 < pairs.row_start.size(); ++i)
    list_ok = pairs.row_start[i] <= pairs.row_start[i + 1];
  for (std::size_t e = 0; list_ok && e < wall_near.size(); ++e)
    list_ok = wall_near[e].i < n && wall_near[e].k < walls_.size();
  list_ok = list_ok && wall_point_at_build.size() == wall_normal_at_build.size();
  if (!list_ok)
    throw std::runtime_error("the simulation state is damaged (neighbour list)");
  displacement_checked = false;
  // The scratch buffers are rebuilt by the next force evaluation.
  old_pairs.clear();
  thread_f.clear();
  thread_t.clear();
}

template <int dim>
double Simulation<dim>::estimate_memory_bytes(double n, unsigned int n_walls,
                                              unsigned int threads,
                                              double pairs_per_particle)
{
  const double per_particle =
      5 * sizeof(V) + 3 * sizeof(S) + 3 * sizeof(double) + sizeof(char) // state
      + sizeof(V) + sizeof(long) + sizeof(std::uint32_t)                // build
      + threads * (sizeof(V) + sizeof(S))                               // thread buffers
      + n_walls * (sizeof(ContactHistory<dim>) + sizeof(V) + sizeof(double)) // walls
      + 2 * pairs_per_particle *
            (sizeof(std::uint32_t) + sizeof(ContactHistory<dim>) + sizeof(V) +
             sizeof(double))                // two lists
      + 2 * sizeof(std::uint32_t)           // their row starts
      + sizeof(double) * (dim + 1)          // positions and radii in cell order
      + n_walls * 2 * sizeof(std::uint32_t) // wall list (at most every particle)
      + 8 * 2 * sizeof(std::uint32_t);      // cell grid: start and fill, <= 8 n cells
  return n * per_particle;
}

template class Simulation<2>;
template class Simulation<3>;
} // namespace cosserat::dem
