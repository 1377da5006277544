#include "dem/engine/particle_io.h"

#include "common/atomic_file.h"
#include "common/vtu_writer.h"

#include "common/input_error.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace cosserat::dem
{
std::vector<std::string> split_csv_line(const std::string& line)
{
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ','))
  {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}

namespace
{
std::vector<std::string> split(const std::string& line)
{
  return split_csv_line(line);
}

bool parse_double(const std::string& s, double& v)
{
  try
  {
    std::size_t used = 0;
    v = std::stod(s, &used);
    return used == s.size();
  }
  catch (...)
  {
    return false;
  }
}

AtomicFile open_output(const std::string& path)
{
  AtomicFile out(path);
  out << std::setprecision(9);
  return out;
}
} // namespace

template <int dim>
std::vector<ParticleRecord<dim>> read_particle_records(const std::string& path)
{
  if (std::filesystem::is_directory(path))
    throw InputError("particle file '" + path +
                     "' is a directory; give a CSV file of particles (columns " +
                     std::string(dim == 2 ? "x, y, r, vx, vy, w"
                                          : "x, y, z, r, vx, vy, vz, wx, wy, wz") +
                     ")");
  std::ifstream in(path);
  if (!in)
    throw InputError("cannot open particle file '" + path + "'");
  const std::size_t n_cols = dim == 2 ? 6 : 10;
  const char* columns =
      dim == 2 ? "x, y, r, vx, vy, w" : "x, y, z, r, vx, vy, vz, wx, wy, wz";
  std::vector<ParticleRecord<dim>> out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line))
  {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#')
      continue;
    const auto cells = split(line);
    std::vector<double> val(cells.size());
    bool numeric = true;
    for (std::size_t k = 0; k < cells.size(); ++k)
      numeric = numeric && parse_double(cells[k], val[k]);
    if (!numeric && out.empty() && line_no == 1)
      continue; // header
    std::ostringstream where;
    where << "particle file '" << path << "', line " << line_no << ": ";
    if (!numeric)
      throw InputError(where.str() + "a value is not a number (columns " + columns + ")");
    if (cells.size() != n_cols)
    {
      std::ostringstream s;
      s << where.str() << "expected " << n_cols << " columns (" << columns << "), found "
        << cells.size();
      throw InputError(s.str());
    }
    for (std::size_t k = 0; k < n_cols; ++k)
      if (!std::isfinite(val[k]))
      {
        std::ostringstream s;
        s << where.str() << "column " << k + 1 << " = " << cells[k]
          << " is not allowed: every value must be a finite number (columns " << columns
          << ")";
        throw InputError(s.str());
      }
    ParticleRecord<dim> p;
    for (int d = 0; d < dim; ++d)
    {
      p.x[d] = val[d];
      p.v[d] = val[dim + 1 + d];
    }
    if constexpr (dim == 2)
      p.w = val[5];
    else
      p.w = Vec<3>{{val[7], val[8], val[9]}};
    p.r = val[dim];
    p.line = line_no;
    if (!(p.r > 0))
      throw InputError(where.str() + "the radius r = " + cells[dim] + " must be > 0");
    out.push_back(p);
  }
  if (out.empty())
    throw InputError("particle file '" + path + "' contains no particles");
  return out;
}

template <int dim>
void check_particle_records(const std::string& path,
                            const std::vector<ParticleRecord<dim>>& ps,
                            Span<const Wall<dim>> walls, double max_overlap)
{
  const std::size_t n = ps.size();
  double rmax = 0;
  for (const auto& p : ps)
    rmax = std::max(rmax, p.r);
  // Sweep along x: only particles closer than r_i + r_max in x can touch.
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k)
    order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return ps[a].x[0] < ps[b].x[0]; });
  for (std::size_t a = 0; a < n; ++a)
  {
    const auto& p = ps[order[a]];
    for (std::size_t b = a + 1; b < n; ++b)
    {
      const auto& q = ps[order[b]];
      if (q.x[0] - p.x[0] >= p.r + rmax)
        break;
      const double dist = norm(p.x - q.x);
      const double overlap = p.r + q.r - dist;
      if (overlap > max_overlap * std::min(p.r, q.r))
      {
        const auto& first = p.line < q.line ? p : q;
        const auto& second = p.line < q.line ? q : p;
        std::ostringstream s;
        s << "particle file '" << path << "', line " << second.line << ": the particle "
          << (dist == 0 ? "coincides with" : "overlaps") << " the particle of line "
          << first.line << " (centre distance " << dist << " m, overlap " << overlap
          << " m, " << 100 * overlap / std::min(p.r, q.r)
          << " % of the smaller radius); allowed: an overlap up to " << 100 * max_overlap
          << " % of the smaller radius ('Sample/Maximum overlap')";
        throw InputError(s.str());
      }
    }
  }
  for (const auto& p : ps)
    for (std::size_t k = 0; k < walls.size(); ++k)
    {
      const auto& wl = walls[k];
      if (!wl.active)
        continue;
      const double d = dot(p.x - wl.point, wl.normal);
      if (d <= (1 - max_overlap) * p.r)
      {
        std::ostringstream s;
        s << "particle file '" << path << "', line " << p.line
          << ": the particle (radius " << p.r << " m) "
          << (d <= 0 ? "lies outside" : "overlaps") << " wall " << k + 1 << " (through (";
        for (int e = 0; e < dim; ++e)
          s << (e ? ", " : "") << wl.point[e];
        s << ") with normal towards the particles (";
        for (int e = 0; e < dim; ++e)
          s << (e ? ", " : "") << wl.normal[e];
        s << "); the centre is " << d << " m from the wall on the inner side); "
          << "allowed: centres inside the walls, overlapping a wall by at most "
          << 100 * max_overlap << " % of the radius ('Sample/Maximum overlap')";
        throw InputError(s.str());
      }
    }
}

template <int dim>
std::size_t read_particles_csv(const std::string& path, Simulation<dim>& sim,
                               double max_overlap)
{
  const auto ps = read_particle_records<dim>(path);
  check_particle_records<dim>(path, ps, sim.walls(), max_overlap);
  for (const auto& p : ps)
    sim.add_particle(p.x, p.r, p.v, p.w);
  return ps.size();
}

template <int dim>
void write_particles_csv(const std::string& path, const Simulation<dim>& sim)
{
  auto out = open_output(path);
  out << (dim == 2 ? "x,y,r,vx,vy,w\n" : "x,y,z,r,vx,vy,vz,wx,wy,wz\n");
  out << std::setprecision(17);
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    for (int d = 0; d < dim; ++d)
      out << sim.positions()[i][d] << ',';
    out << sim.radii()[i];
    for (int d = 0; d < dim; ++d)
      out << ',' << sim.velocities()[i][d];
    if constexpr (dim == 2)
      out << ',' << sim.spins()[i];
    else
      out << ',' << sim.spins()[i][0] << ',' << sim.spins()[i][1] << ','
          << sim.spins()[i][2];
    out << '\n';
  }
  out.commit();
}

template <int dim>
std::vector<unsigned int> coordination_numbers(const Simulation<dim>& sim)
{
  std::vector<unsigned int> c(sim.n_particles(), 0);
  for (const auto& ct : sim.contacts())
  {
    ++c[ct.i];
    if (ct.j >= 0)
      ++c[ct.j];
  }
  return c;
}

namespace
{
/// x, y, z of a position (z = 0 in 2D).
template <int dim>
void push_point3(std::vector<double>& out, const Vec<dim>& p)
{
  out.push_back(p[0]);
  out.push_back(p[1]);
  out.push_back(dim == 3 ? p[dim - 1] : 0.0);
}

template <int dim>
void push_spin3(std::vector<double>& out, const Spin<dim>& w)
{
  for (int d = 0; d < 3; ++d)
    out.push_back(spin_component(w, d));
}
} // namespace

template <int dim>
std::vector<std::array<double, 9>> particle_stresses(const Simulation<dim>& sim)
{
  std::vector<std::array<double, 9>> s(sim.n_particles(), std::array<double, 9>{});
  const auto x = sim.positions();
  auto add = [&](std::size_t p, const Vec<dim>& point, const Vec<dim>& f)
  {
    const Vec<dim> l = point - x[p];
    for (int a = 0; a < dim; ++a)
      for (int b = 0; b < dim; ++b)
        s[p][3 * a + b] += l[a] * f[b];
  };
  for (const auto& c : sim.contacts())
  {
    add(c.i, c.point, c.force);
    if (c.j >= 0)
      add(static_cast<std::size_t>(c.j), c.point, -1.0 * c.force);
  }
  const auto r = sim.radii();
  for (std::size_t p = 0; p < s.size(); ++p)
  {
    const double v = ball_volume<dim>(r[p]);
    for (double& e : s[p])
      e /= v;
  }
  return s;
}

template <int dim>
void write_particles_vtu(const std::string& path, const Simulation<dim>& sim)
{
  const std::size_t n = sim.n_particles();
  const auto coord = coordination_numbers(sim);
  const auto stress = particle_stresses(sim);
  VtuWriter vtu;
  std::vector<double> xyz, vel, spin, force, torque, st;
  std::vector<std::int64_t> conn(n), offsets(n), id(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    push_point3<dim>(xyz, sim.positions()[i]);
    push_point3<dim>(vel, sim.velocities()[i]);
    push_spin3<dim>(spin, sim.spins()[i]);
    push_point3<dim>(force, sim.forces()[i]);
    push_spin3<dim>(torque, sim.torques()[i]);
    st.insert(st.end(), stress[i].begin(), stress[i].end());
    conn[i] = id[i] = static_cast<std::int64_t>(i);
    offsets[i] = static_cast<std::int64_t>(i + 1);
  }
  vtu.points(std::move(xyz));
  vtu.cells(conn, offsets, std::vector<std::uint8_t>(n, 1));
  vtu.point_data("id", id);
  vtu.point_data("radius", std::vector<double>(sim.radii().begin(), sim.radii().end()));
  vtu.point_data("velocity", vel, 3);
  vtu.point_data("spin", spin, 3);
  vtu.point_data("force", force, 3);
  vtu.point_data("torque", torque, 3);
  vtu.point_data("stress", st, 9);
  vtu.point_data("coordination", std::vector<std::int32_t>(coord.begin(), coord.end()));
  auto out = open_output(path);
  vtu.write(out);
  out.commit();
}

template <int dim>
void write_contacts_vtu(const std::string& path, const Simulation<dim>& sim)
{
  const auto cs = sim.contacts();
  const std::size_t n = cs.size();
  VtuWriter vtu;
  std::vector<double> xyz, fn, ft, force;
  std::vector<std::int64_t> conn(2 * n), offsets(n), first(n), second(n);
  std::vector<std::int32_t> wall(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    const auto& c = cs[k];
    push_point3<dim>(xyz, sim.positions()[c.i]);
    // the other end at the image next to i (periodic boundaries)
    push_point3<dim>(xyz, c.j >= 0 ? sim.positions()[c.i] - c.separation : c.point);
    conn[2 * k] = static_cast<std::int64_t>(2 * k);
    conn[2 * k + 1] = static_cast<std::int64_t>(2 * k + 1);
    offsets[k] = static_cast<std::int64_t>(2 * k + 2);
    fn.push_back(c.normal_force);
    ft.push_back(norm(c.force - dot(c.force, c.normal) * c.normal));
    push_point3<dim>(force, c.force);
    first[k] = c.i;
    second[k] = c.j; // -(wall index + 1) for a wall
    wall[k] = c.j < 0 ? 1 : 0;
  }
  vtu.points(std::move(xyz));
  vtu.cells(conn, offsets, std::vector<std::uint8_t>(n, 3));
  vtu.cell_data("normal_force", fn);
  vtu.cell_data("tangential_force", ft);
  vtu.cell_data("force", force, 3);
  vtu.cell_data("particle", first);
  vtu.cell_data("other", second);
  vtu.cell_data("wall_contact", wall);
  auto out = open_output(path);
  vtu.write(out);
  out.commit();
}

void PvdSeries::restore(const std::vector<std::pair<double, std::string>>& files)
{
  entries = files;
  if (entries.empty())
    return;
  entries.pop_back();
  add(files.back().first, files.back().second);
}

void PvdSeries::add(double time, const std::string& file)
{
  entries.emplace_back(time, file);
  auto out = open_output(path);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" "
         "version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, f] : entries)
    out << "<DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\"" << f
        << "\"/>\n";
  out << "</Collection>\n</VTKFile>\n";
  out.commit();
}

template std::vector<ParticleRecord<2>> read_particle_records(const std::string&);
template std::vector<ParticleRecord<3>> read_particle_records(const std::string&);
template void check_particle_records(const std::string&,
                                     const std::vector<ParticleRecord<2>>&,
                                     Span<const Wall<2>>, double);
template void check_particle_records(const std::string&,
                                     const std::vector<ParticleRecord<3>>&,
                                     Span<const Wall<3>>, double);
template std::size_t read_particles_csv(const std::string&, Simulation<2>&, double);
template std::size_t read_particles_csv(const std::string&, Simulation<3>&, double);
template void write_particles_csv(const std::string&, const Simulation<2>&);
template void write_particles_csv(const std::string&, const Simulation<3>&);
template std::vector<unsigned int> coordination_numbers(const Simulation<2>&);
template std::vector<unsigned int> coordination_numbers(const Simulation<3>&);
template std::vector<std::array<double, 9>> particle_stresses(const Simulation<2>&);
template std::vector<std::array<double, 9>> particle_stresses(const Simulation<3>&);
template void write_particles_vtu(const std::string&, const Simulation<2>&);
template void write_particles_vtu(const std::string&, const Simulation<3>&);
template void write_contacts_vtu(const std::string&, const Simulation<2>&);
template void write_contacts_vtu(const std::string&, const Simulation<3>&);
} // namespace cosserat::dem
