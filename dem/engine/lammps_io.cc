#include "dem/engine/lammps_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace cosserat::dem::lammps
{
double tsuji_alpha(double e)
{
  // The polynomial of LAMMPS's pair granular, damping tsuji.
  return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * std::pow(e, 3) +
         27.467 * std::pow(e, 4) - 18.022 * std::pow(e, 5) + 4.8218 * std::pow(e, 6);
}

double tsuji_restitution(double alpha)
{
  if (alpha <= tsuji_alpha(1.0))
    return 1.0;
  // alpha(e) falls monotonically from 1.27 at e = 0 to 3e-4 at e = 1.
  double lo = 0, hi = 1;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it)
  {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace
{
std::string number(double x)
{
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

/// The model arguments of one kind of contact.
std::string model(const ContactParameters& p, const NormalCoefficients& c, double mu)
{
  const bool hertz = c.law == NormalLaw::hertz;
  // The Tsuji factor of our dashpot: 2 zeta (linear), 2 zeta sqrt(3/2) (Hertz,
  // whose dashpot is 2 zeta sqrt(m* 3/2 k_hz delta^{1/2})).
  const double alpha = 2 * c.zeta * (hertz ? std::sqrt(1.5) : 1.0);
  // Undamped: the "velocity" damping with a zero coefficient (Tsuji's
  // polynomial leaves alpha(1) = 3e-4, not 0).
  const bool damped = c.zeta > 0;
  const double e = damped ? tsuji_restitution(alpha) : 0.0;
  const double x_t = p.tangential_damping ? std::sqrt(p.tangential_stiffness_ratio) : 0.0;
  std::ostringstream s;
  // No tangential spring or no friction: no tangential force (ours skips the
  // spring where k_t = 0 and caps it at 0 where mu = 0).
  const bool tangential = p.tangential_stiffness_ratio > 0 && mu > 0;
  if (!tangential)
    s << (hertz ? "hertz " + number(4.0 / 3.0 * c.e_star) : "hooke " + number(c.k_lin))
      << ' ' << number(e) << " tangential linear_nohistory 0 0";
  else if (!hertz)
    s << "hooke " << number(c.k_lin) << ' ' << number(e) << " tangential linear_history "
      << number(p.tangential_stiffness_ratio * c.k_lin) << ' ' << number(x_t) << ' '
      << number(mu);
  else
    s << "hertz " << number(4.0 / 3.0 * c.e_star) << ' ' << number(e)
      << " tangential mindlin_rescale "
      << number(p.tangential_stiffness_ratio * 2.0 * c.e_star) << ' ' << number(x_t)
      << ' ' << number(mu);
  s << (damped ? " damping tsuji" : " damping velocity");
  return s.str();
}
} // namespace

GranularModel granular_model(const ContactParameters& p, int dim)
{
  GranularModel g;
  const ContactModel m = ContactModel::compose(p, dim);
  g.pair = model(p, m.particle_pair, p.friction);
  g.wall = model(p, m.particle_wall, p.wall_friction);
  if (m.rolling != ResistanceModel::none)
    g.not_exported.push_back("rolling resistance");
  if (m.torsion != ResistanceModel::none)
    g.not_exported.push_back("torsion resistance");
  if (p.local_damping > 0)
    g.not_exported.push_back("Cundall's local damping " + number(p.local_damping));
  if (p.normal_law == NormalLaw::hertz &&
      p.tangential_model == TangentialModel::linear_history)
    g.not_exported.push_back("the linear-history tangential model (mindlin_rescale is "
                             "the incremental one)");
  return g;
}

template <int dim>
void write_data_file(std::ostream& out, const Simulation<dim>& sim, const Vec<dim>& lo,
                     const Vec<dim>& hi, const std::vector<Vec<dim>>& extra,
                     double extra_radius)
{
  const std::size_t n = sim.n_particles();
  const auto x = sim.positions();
  const auto r = sim.radii();
  const auto v = sim.velocities();
  const auto w = sim.spins();
  double r_max = extra_radius;
  for (double ri : r)
    r_max = std::max(r_max, ri);
  out << std::setprecision(17);
  out << "LAMMPS data file of " << n << " particles (cosserat-dem)\n\n"
      << n + extra.size() << " atoms\n"
      << (extra.empty() ? 1 : 2) << " atom types\n\n";
  for (int d = 0; d < 3; ++d)
  {
    const char* axis = d == 0 ? "x" : d == 1 ? "y" : "z";
    if (d < dim)
      out << lo[d] << ' ' << hi[d];
    else
      out << -r_max << ' ' << r_max;
    out << ' ' << axis << "lo " << axis << "hi\n";
  }
  const double rho = sim.contact.density;
  // The mass of a particle: a sphere of density rho (3D), a disk of unit
  // thickness (2D, LAMMPS takes a sphere of the density given here).
  auto density = [&](double ri) { return dim == 3 ? rho : 3.0 * rho / (4.0 * ri); };
  out << "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < n; ++i)
  {
    out << i + 1 << " 1 " << 2 * r[i] << ' ' << density(r[i]);
    for (int d = 0; d < 3; ++d)
      out << ' ' << (d < dim ? x[i][d] : 0.0);
    out << '\n';
  }
  for (std::size_t k = 0; k < extra.size(); ++k)
  {
    out << n + k + 1 << " 2 " << 2 * extra_radius << ' ' << rho;
    for (int d = 0; d < 3; ++d)
      out << ' ' << (d < dim ? extra[k][d] : 0.0);
    out << '\n';
  }
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < n; ++i)
  {
    out << i + 1;
    for (int d = 0; d < 3; ++d)
      out << ' ' << (d < dim ? v[i][d] : 0.0);
    for (int d = 0; d < 3; ++d)
      out << ' ' << spin_component(w[i], d);
    out << '\n';
  }
  for (std::size_t k = 0; k < extra.size(); ++k)
    out << n + k + 1 << " 0 0 0 0 0 0\n";
}

std::size_t DumpFrame::column(const std::string& name) const
{
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end())
  {
    std::string have;
    for (const auto& c : columns)
      have += (have.empty() ? "" : " ") + c;
    throw std::runtime_error(source + ": the dump has no column '" + name +
                             "' (it has: " + have + ")");
  }
  return static_cast<std::size_t>(it - columns.begin());
}

std::vector<DumpFrame> read_dump(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open the LAMMPS dump " + path);
  std::vector<DumpFrame> frames;
  std::string line;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& why)
  { throw std::runtime_error(path + ", line " + std::to_string(line_no) + ": " + why); };
  auto next = [&]()
  {
    if (!std::getline(in, line))
      fail("the dump ends inside a frame");
    ++line_no;
  };
  while (std::getline(in, line))
  {
    ++line_no;
    if (line.empty())
      continue;
    if (line.rfind("ITEM: TIMESTEP", 0) != 0)
      fail("expected 'ITEM: TIMESTEP', found '" + line + "'");
    DumpFrame f;
    f.source = path;
    next();
    f.step = std::stoull(line);
    next();
    if (line.rfind("ITEM: NUMBER OF", 0) != 0)
      fail("expected 'ITEM: NUMBER OF ATOMS' or 'ENTRIES'");
    next();
    const std::size_t count = std::stoull(line);
    next();
    if (line.rfind("ITEM: BOX BOUNDS", 0) != 0)
      fail("expected 'ITEM: BOX BOUNDS'");
    for (int d = 0; d < 3; ++d)
    {
      next();
      std::istringstream b(line);
      b >> f.box[d][0] >> f.box[d][1];
    }
    next();
    const std::string atoms = "ITEM: ATOMS ", entries = "ITEM: ENTRIES ";
    std::string names;
    if (line.rfind(atoms, 0) == 0)
      names = line.substr(atoms.size());
    else if (line.rfind(entries, 0) == 0)
      names = line.substr(entries.size());
    else
      fail("expected 'ITEM: ATOMS' or 'ITEM: ENTRIES' with the column names");
    std::istringstream cn(names);
    for (std::string c; cn >> c;)
      f.columns.push_back(c);
    f.rows.resize(count);
    for (auto& row : f.rows)
    {
      next();
      std::istringstream values(line);
      row.resize(f.columns.size());
      for (auto& v : row)
        if (!(values >> v))
          fail("expected " + std::to_string(f.columns.size()) + " numbers");
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

template <int dim>
ParticleSnapshot<dim> snapshot_from_dumps(const DumpFrame& atoms, const DumpFrame* pairs,
                                          const std::vector<DumpWall>& walls,
                                          const PairColumns& pc)
{
  ParticleSnapshot<dim> s;
  s.step = atoms.step;
  const std::size_t c_id = atoms.column("id"), c_r = atoms.column("radius");
  const bool typed = std::find(atoms.columns.begin(), atoms.columns.end(), "type") !=
                     atoms.columns.end();
  const char* xs[] = {"x", "y", "z"};
  const char* vs[] = {"vx", "vy", "vz"};
  const char* ws[] = {"omegax", "omegay", "omegaz"};
  std::size_t c_x[3], c_v[3], c_w[3];
  const bool moving =
      std::find(atoms.columns.begin(), atoms.columns.end(), "vx") != atoms.columns.end();
  for (int d = 0; d < 3; ++d)
  {
    c_x[d] = d < dim ? atoms.column(xs[d]) : 0;
    if (moving)
    {
      c_v[d] = d < dim ? atoms.column(vs[d]) : 0;
      c_w[d] = atoms.column(ws[d]);
    }
  }
  // Sorted by id, the order of the exported particles.
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < atoms.rows.size(); ++k)
    if (!typed || atoms.rows[k][atoms.column("type")] == 1)
      order.push_back(k);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b)
            { return atoms.rows[a][c_id] < atoms.rows[b][c_id]; });
  std::unordered_map<long, std::uint32_t> index;
  for (std::size_t k : order)
  {
    const auto& row = atoms.rows[k];
    index[std::lround(row[c_id])] = static_cast<std::uint32_t>(s.x.size());
    Vec<dim> x{}, v{};
    Spin<dim> w{};
    for (int d = 0; d < dim; ++d)
    {
      x[d] = row[c_x[d]];
      if (moving)
        v[d] = row[c_v[d]];
    }
    if (moving)
    {
      if constexpr (dim == 2)
        w = row[c_w[2]];
      else
        w = Vec<3>{{row[c_w[0]], row[c_w[1]], row[c_w[2]]}};
    }
    s.x.push_back(x);
    s.v.push_back(v);
    s.w.push_back(w);
    s.rotation.push_back(Spin<dim>{});
    s.r.push_back(row[c_r]);
  }
  if (pairs)
  {
    const std::size_t a1 = pairs->column(pc.atom1), a2 = pairs->column(pc.atom2);
    const std::size_t cd = pairs->column(pc.dist);
    const std::size_t cf[3] = {pairs->column(pc.fx), pairs->column(pc.fy),
                               pairs->column(pc.fz)};
    const std::size_t ct[3] = {pairs->column(pc.tx), pairs->column(pc.ty),
                               pairs->column(pc.tz)};
    for (const auto& e : pairs->rows)
    {
      const auto ii = index.find(std::lround(e[a1])), jj = index.find(std::lround(e[a2]));
      if (ii == index.end() || jj == index.end())
        continue; // a pilot atom
      const std::uint32_t i = ii->second, j = jj->second;
      const double dist = e[cd];
      const double delta = s.r[i] + s.r[j] - dist;
      if (!(delta > 0) || !(dist > 0))
        continue;
      ContactInfo<dim> c{};
      c.i = i;
      c.j = static_cast<int>(j);
      c.separation = s.x[i] - s.x[j];
      c.normal = (1.0 / norm(c.separation)) * c.separation;
      c.point = s.x[i] - (s.r[i] - 0.5 * delta) * c.normal;
      for (int d = 0; d < dim; ++d)
        c.force[d] = e[cf[d]] + e[ct[d]];
      c.normal_force = dot(c.force, c.normal);
      s.contact_list.push_back(c);
    }
  }
  for (std::size_t k = 0; k < walls.size(); ++k)
  {
    const auto& wl = walls[k];
    const std::size_t cflag = atoms.column(wl.flag);
    const std::size_t cf[3] = {atoms.column(wl.fx), atoms.column(wl.fy),
                               atoms.column(wl.fz)};
    for (std::size_t q = 0; q < order.size(); ++q)
    {
      const auto& row = atoms.rows[order[q]];
      if (row[cflag] == 0)
        continue;
      ContactInfo<dim> c{};
      c.i = static_cast<std::uint32_t>(q);
      c.j = -static_cast<int>(k) - 1;
      c.normal[wl.axis] = wl.side;
      const double delta = s.r[q] - wl.side * (s.x[q][wl.axis] - wl.position);
      c.point = s.x[q] - (s.r[q] - delta) * c.normal;
      for (int d = 0; d < dim; ++d)
        c.force[d] = row[cf[d]];
      c.normal_force = dot(c.force, c.normal);
      s.contact_list.push_back(c);
    }
  }
  return s;
}

template void write_data_file(std::ostream&, const Simulation<2>&, const Vec<2>&,
                              const Vec<2>&, const std::vector<Vec<2>>&, double);
template void write_data_file(std::ostream&, const Simulation<3>&, const Vec<3>&,
                              const Vec<3>&, const std::vector<Vec<3>>&, double);
template ParticleSnapshot<2> snapshot_from_dumps(const DumpFrame&, const DumpFrame*,
                                                 const std::vector<DumpWall>&,
                                                 const PairColumns&);
template ParticleSnapshot<3> snapshot_from_dumps(const DumpFrame&, const DumpFrame*,
                                                 const std::vector<DumpWall>&,
                                                 const PairColumns&);
} // namespace cosserat::dem::lammps
