#include "dem/engine/computes.h"

#include "common/atomic_file.h"
#include "common/binary_io.h"
#include "dem/engine/averaging.h"
#include "dem/engine/field_maps.h"

#include <algorithm>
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
} // namespace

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
  template std::vector<std::string> notify(                                              \
      const std::vector<std::shared_ptr<Compute<dim>>>&, const Simulation<dim>&,         \
      const std::string&);
COSSERAT_DEM_INSTANTIATE(2)
COSSERAT_DEM_INSTANTIATE(3)
#undef COSSERAT_DEM_INSTANTIATE
} // namespace cosserat::dem
