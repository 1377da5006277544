#include "dem/engine/computes.h"

#include "common/atomic_file.h"
#include "common/binary_io.h"
#include "dem/engine/averaging.h"
#include "dem/engine/field_maps.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace cosserat::dem
{
template <int dim>
SampleExtent<dim> sample_extent(const Simulation<dim>& sim)
{
  SampleExtent<dim> e;
  for (int d = 0; d < dim; ++d)
  {
    e.lo[d] = 1e300;
    e.hi[d] = -1e300;
  }
  const auto x = sim.positions();
  const auto r = sim.radii();
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    for (int d = 0; d < dim; ++d)
    {
      e.lo[d] = std::min(e.lo[d], x[i][d] - r[i]);
      e.hi[d] = std::max(e.hi[d], x[i][d] + r[i]);
    }
    e.mean_diameter += 2 * r[i];
  }
  e.mean_diameter /= sim.n_particles();
  return e;
}

namespace
{
template <int dim>
class PoreRatioMap : public Compute<dim>
{
public:
  PoreRatioMap(std::string dir, double spacing, double cell)
      : dir(std::move(dir)), spacing(spacing), cell(cell)
  {
  }
  std::string name() const override { return "pore-ratio map"; }
  std::string observe(const Simulation<dim>& sim, const std::string& event) override
  {
    if (event != "isotropic")
      return "";
    write_plane_grid_csv(dir + "/pore_ratio_map.csv",
                         pore_ratio_map<dim>(sim, spacing, cell), "e");
    return "pore-ratio map of the prepared sample written to pore_ratio_map.csv";
  }

private:
  std::string dir;
  double spacing, cell;
};

template <int dim>
class RotationMap : public Compute<dim>
{
public:
  RotationMap(std::string dir, double spacing, double cell)
      : dir(std::move(dir)), spacing(spacing), cell(cell)
  {
  }
  std::string name() const override { return "rotation map"; }
  std::string observe(const Simulation<dim>& sim, const std::string& event) override
  {
    if (event == "generated" || event == "isotropic" || event == "end")
      return "";
    std::ostringstream file;
    file << "rotation_map_" << std::setw(4) << std::setfill('0') << count++ << ".csv";
    write_plane_grid_csv(dir + "/" + file.str(), rotation_map<dim>(sim, spacing, cell),
                         "rotation");
    return "";
  }
  void write_restart(std::ostream& out) const override { write_raw(out, count); }
  void read_restart(std::istream& in) override { read_raw(in, count); }

private:
  std::string dir;
  double spacing, cell;
  unsigned int count = 0;
};

template <int dim>
class GridAverages : public Compute<dim>
{
public:
  GridAverages(std::string dir, double spacing, double diameter)
      : dir(std::move(dir)), spacing(spacing), diameter(diameter)
  {
  }
  std::string name() const override { return "grid averages"; }
  std::string observe(const Simulation<dim>& sim, const std::string& event) override
  {
    if (event != "end")
      return "";
    const auto e = sample_extent(sim);
    const double D = diameter * e.mean_diameter;
    Vec<dim> glo = e.lo, ghi = e.hi;
    for (int d = 0; d < dim; ++d)
    {
      glo[d] += 0.5 * D;
      ghi[d] -= 0.5 * D;
      if (ghi[d] < glo[d])
        glo[d] = ghi[d] = 0.5 * (e.lo[d] + e.hi[d]);
    }
    const auto g = map_to_grid<dim>(sim, glo, ghi, spacing * e.mean_diameter, D);
    write_grid_csv<dim>(dir + "/grid_averages.csv", g);
    write_grid_vtu<dim>(dir + "/grid_averages.vtu", g);
    return "averages on " + std::to_string(g.size()) +
           " grid points written to grid_averages.csv/.vtu";
  }

private:
  std::string dir;
  double spacing, diameter;
};

template <int dim>
class StressAsymmetry : public Compute<dim>
{
public:
  explicit StressAsymmetry(std::string dir) : dir(std::move(dir)) {}
  std::string name() const override { return "stress asymmetry"; }
  std::string observe(const Simulation<dim>& sim, const std::string& event) override
  {
    if (event != "end")
      return "";
    const auto e = sample_extent(sim);
    Vec<dim> alo = e.lo, ahi = e.hi;
    if constexpr (dim == 3)
    {
      // Average over the middle of the plane-strain depth.
      alo[1] = ahi[1] = 0.5 * (e.lo[1] + e.hi[1]);
    }
    const auto rows = stress_asymmetry_study<dim>(sim, alo, ahi);
    AtomicFile out(dir + "/stress_asymmetry.csv");
    out << "# Table 2.1: median skew stress over principal stresses, inside and outside "
           "the band "
           "(band = highest fifth of the local spin magnitude)\n"
        << "d_a_over_d50,inside_s_over_sigma1,inside_s_over_sigma3,outside_s_over_sigma1,"
           "outside_s_over_sigma3,n_inside,n_outside\n";
    for (const auto& r : rows)
      out << r.diameter_over_d50 << ',' << r.inside_s_sigma1 << ',' << r.inside_s_sigma3
          << ',' << r.outside_s_sigma1 << ',' << r.outside_s_sigma3 << ',' << r.n_inside
          << ',' << r.n_outside << '\n';
    out.commit();
    return "stress asymmetry (Table 2.1) written to stress_asymmetry.csv";
  }

private:
  std::string dir;
};
template <int dim>
class ShearProfile : public Compute<dim>
{
public:
  ShearProfile(std::string dir, double bin) : dir(std::move(dir)), bin(bin) {}
  std::string name() const override { return "shear profile"; }
  std::string observe(const Simulation<dim>& sim, const std::string& event) override
  {
    const std::size_t n = sim.n_particles();
    if (event == "shear start")
    {
      reference.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        reference[i] = sim.unwrapped_position(i);
      start_time = sim.time;
      return "";
    }
    if ((event != "shear" && event != "final") || reference.size() != n)
      return "";
    constexpr int a = dim - 1;
    double d_mean = 0, lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < n; ++i)
    {
      d_mean += 2 * sim.radii()[i];
      lo = std::min(lo, sim.positions()[i][a]);
      hi = std::max(hi, sim.positions()[i][a]);
    }
    d_mean /= n;
    const double h = bin * d_mean;
    const std::size_t bins = std::max<std::size_t>(1, std::ceil((hi - lo) / h));
    std::vector<double> u1(bins, 0), u2(bins, 0), om(bins, 0), v1(bins, 0), vol(bins, 0);
    // The bins' particles on the rough layers (fixed), to mark those bins.
    std::vector<std::size_t> fixed_count(bins, 0);
    std::vector<std::size_t> count(bins, 0);
    for (std::size_t i = 0; i < n; ++i)
    {
      const std::size_t b =
          std::min(bins - 1, static_cast<std::size_t>((sim.positions()[i][a] - lo) / h));
      const Vec<dim> u = sim.unwrapped_position(i) - reference[i];
      u1[b] += u[0];
      u2[b] += u[a];
      if constexpr (dim == 2)
        om[b] += sim.rotations()[i];
      else
        om[b] -= sim.rotations()[i][1];
      v1[b] += sim.velocities()[i][0];
      vol[b] += ball_volume<dim>(sim.radii()[i]);
      fixed_count[b] += sim.fixed_particles()[i] != 0;
      ++count[b];
    }
    double area = 1;
    for (int d = 0; d < dim - 1; ++d)
      area *= sim.period(d) > 0 ? sim.period(d) : 1.0;
    std::ostringstream out;
    const double elapsed = sim.time - start_time;
    out << "# shear profile at step " << sim.step_count << ", t = " << sim.time
        << " s: bins of " << bin << " mean diameters (d_mean = " << 1e3 * d_mean
        << " mm) along the layer; y [mm] from the lowest particle centre; u1, u2 [mm] "
        << "since the shear start; omega [rad] in the x-y plane of the FE model "
        << "(counter-clockwise positive); v1 = the velocity now, v1_mean = u1 over the "
        << "time since the shear start [m/s]; rough = the share of the bin's particles "
        << "on the rough layers\n"
        << "y,u1,u2,omega,v1_m_per_s,v1_mean_m_per_s,solid_fraction,n,rough\n"
        << std::setprecision(9);
    for (std::size_t b = 0; b < bins; ++b)
    {
      if (count[b] == 0)
        continue;
      const double c = static_cast<double>(count[b]);
      out << 1e3 * (b + 0.5) * h << ',' << 1e3 * u1[b] / c << ',' << 1e3 * u2[b] / c
          << ',' << om[b] / c << ',' << v1[b] / c << ','
          << (elapsed > 0 ? u1[b] / c / elapsed : 0.0) << ',' << vol[b] / (area * h)
          << ',' << count[b] << ',' << fixed_count[b] / c << '\n';
    }
    std::string file = "profile.csv";
    if (event == "shear")
    {
      std::ostringstream f;
      f << "profile_" << std::setw(4) << std::setfill('0') << count_written++ << ".csv";
      file = f.str();
    }
    AtomicFile f(dir + "/" + file);
    f << out.str();
    f.commit();
    return event == "final" ? "profiles across the layer written to profile.csv" : "";
  }
  void write_restart(std::ostream& out) const override
  {
    write_raw(out, reference);
    write_raw(out, count_written);
    write_raw(out, start_time);
  }
  void read_restart(std::istream& in) override
  {
    read_raw(in, reference);
    read_raw(in, count_written);
    read_raw(in, start_time);
  }

private:
  std::string dir;
  double bin;
  std::vector<Vec<dim>> reference;
  unsigned int count_written = 0;
  double start_time = 0;
};
} // namespace

template <int dim>
std::shared_ptr<Compute<dim>> shear_profile_compute(const std::string& dir, double bin)
{
  return std::make_shared<ShearProfile<dim>>(dir, bin);
}

template <int dim>
std::shared_ptr<Compute<dim>> pore_ratio_map_compute(const std::string& dir,
                                                     double spacing, double cell)
{
  return std::make_shared<PoreRatioMap<dim>>(dir, spacing, cell);
}

template <int dim>
std::shared_ptr<Compute<dim>> rotation_map_compute(const std::string& dir, double spacing,
                                                   double cell)
{
  return std::make_shared<RotationMap<dim>>(dir, spacing, cell);
}

template <int dim>
std::shared_ptr<Compute<dim>> grid_average_compute(const std::string& dir, double spacing,
                                                   double diameter)
{
  return std::make_shared<GridAverages<dim>>(dir, spacing, diameter);
}

template <int dim>
std::shared_ptr<Compute<dim>> stress_asymmetry_compute(const std::string& dir)
{
  return std::make_shared<StressAsymmetry<dim>>(dir);
}

template <int dim>
std::string save_computes(const std::vector<std::shared_ptr<Compute<dim>>>& computes)
{
  std::ostringstream out(std::ios::binary);
  write_raw(out, static_cast<std::uint64_t>(computes.size()));
  for (const auto& c : computes)
  {
    std::ostringstream one(std::ios::binary);
    c->write_restart(one);
    write_raw(out, c->name());
    write_raw(out, one.str());
  }
  return out.str();
}

template <int dim>
void restore_computes(const std::vector<std::shared_ptr<Compute<dim>>>& computes,
                      const std::string& data)
{
  if (data.empty())
    return;
  std::istringstream in(data);
  std::uint64_t n = 0;
  read_raw(in, n);
  for (std::uint64_t k = 0; k < n; ++k)
  {
    std::string name, blob;
    read_raw(in, name);
    read_raw(in, blob);
    for (const auto& c : computes)
      if (c->name() == name)
      {
        std::istringstream one(blob);
        c->read_restart(one);
      }
  }
}

template <int dim>
std::vector<std::string>
notify(const std::vector<std::shared_ptr<Compute<dim>>>& computes,
       const Simulation<dim>& sim, const std::string& event)
{
  std::vector<std::string> lines;
  for (const auto& c : computes)
  {
    std::string line = c->observe(sim, event);
    if (!line.empty())
      lines.push_back(std::move(line));
  }
  return lines;
}

#define COSSERAT_DEM_INSTANTIATE(dim)                                                    \
  template SampleExtent<dim> sample_extent(const Simulation<dim>&);                      \
  template std::shared_ptr<Compute<dim>> pore_ratio_map_compute<dim>(const std::string&, \
                                                                     double, double);    \
  template std::shared_ptr<Compute<dim>> rotation_map_compute<dim>(const std::string&,   \
                                                                   double, double);      \
  template std::shared_ptr<Compute<dim>> grid_average_compute<dim>(const std::string&,   \
                                                                   double, double);      \
  template std::shared_ptr<Compute<dim>> stress_asymmetry_compute<dim>(                  \
      const std::string&);                                                               \
  template std::shared_ptr<Compute<dim>> shear_profile_compute<dim>(const std::string&,  \
                                                                    double);             \
  template std::string save_computes(const std::vector<std::shared_ptr<Compute<dim>>>&); \
  template void restore_computes(const std::vector<std::shared_ptr<Compute<dim>>>&,      \
                                 const std::string&);                                    \
  template std::vector<std::string> notify(                                              \
      const std::vector<std::shared_ptr<Compute<dim>>>&, const Simulation<dim>&,         \
      const std::string&);
COSSERAT_DEM_INSTANTIATE(2)
COSSERAT_DEM_INSTANTIATE(3)
#undef COSSERAT_DEM_INSTANTIATE
} // namespace cosserat::dem
