#include "dem/engine/averaging.h"

#include "common/atomic_file.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numeric>
#include <stdexcept>

namespace cosserat::dem
{
template <int dim>
double ball_intersection_volume(double R, double r, double d)
{
  if (d >= R + r)
    return 0.0;
  const double m = std::min(R, r);
  if (d <= std::abs(R - r))
    return ball_volume<dim>(m);
  if constexpr (dim == 2)
  {
    const double a =
        r * r * std::acos(std::clamp((d * d + r * r - R * R) / (2 * d * r), -1.0, 1.0)) +
        R * R * std::acos(std::clamp((d * d + R * R - r * r) / (2 * d * R), -1.0, 1.0));
    const double k = (-d + r + R) * (d + r - R) * (d - r + R) * (d + r + R);
    return a - 0.5 * std::sqrt(std::max(k, 0.0));
  }
  else
  {
    return M_PI * (R + r - d) * (R + r - d) *
           (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) / (12 * d);
  }
}

template <int dim>
std::array<double, dim> symmetric_eigenvalues(const Tensor<dim>& t)
{
  if constexpr (dim == 2)
  {
    const double m = 0.5 * (t[0][0] + t[1][1]);
    const double h =
        std::sqrt(0.25 * (t[0][0] - t[1][1]) * (t[0][0] - t[1][1]) + t[0][1] * t[0][1]);
    return {m - h, m + h};
  }
  else
  {
    const double p1 = t[0][1] * t[0][1] + t[0][2] * t[0][2] + t[1][2] * t[1][2];
    std::array<double, 3> e;
    if (p1 == 0.0)
      e = {t[0][0], t[1][1], t[2][2]};
    else
    {
      const double q = (t[0][0] + t[1][1] + t[2][2]) / 3;
      const double p2 = (t[0][0] - q) * (t[0][0] - q) + (t[1][1] - q) * (t[1][1] - q) +
                        (t[2][2] - q) * (t[2][2] - q) + 2 * p1;
      const double p = std::sqrt(p2 / 6);
      Tensor<3> b;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          b[i][j] = (t[i][j] - (i == j ? q : 0.0)) / p;
      const double det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) -
                         b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
                         b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
      const double phi = std::acos(std::clamp(det / 2, -1.0, 1.0)) / 3;
      const double e1 = q + 2 * p * std::cos(phi);
      const double e3 = q + 2 * p * std::cos(phi + 2 * M_PI / 3);
      e = {e1, 3 * q - e1 - e3, e3};
    }
    std::sort(e.begin(), e.end());
    return e;
  }
}

template <int dim>
StressAverage<dim> average_stress(const ParticleSnapshot<dim>& sim,
                                  const Vec<dim>& centre, double diameter)
{
  StressAverage<dim> a;
  const double R = 0.5 * diameter;
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
    a.volume += ball_intersection_volume<dim>(R, sim.radii()[i],
                                              norm(sim.positions()[i] - centre));
  for (const auto& c : sim.contacts())
  {
    if (norm_squared(c.point - centre) > R * R)
      continue;
    // Sum over both particles of (x_c - x_p) (x) f_p: -(x_i - x_j) (x) f_i for a pair.
    const Vec<dim> l = c.j >= 0 ? -1.0 * c.separation : c.point - sim.positions()[c.i];
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        a.sigma[i][j] += l[i] * c.force[j];
    ++a.n_contacts;
  }
  a.region_volume = ball_volume<dim>(R);
  for (auto& row : a.sigma)
    for (auto& s : row)
      s /= a.region_volume;
  Tensor<dim> sym;
  double skew2 = 0;
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j)
    {
      sym[i][j] = 0.5 * (a.sigma[i][j] + a.sigma[j][i]);
      if (i < j)
        skew2 += std::pow(0.5 * (a.sigma[i][j] - a.sigma[j][i]), 2);
    }
  a.skew = std::sqrt(skew2);
  const auto e = symmetric_eigenvalues<dim>(sym);
  a.sigma_1 = e[0];       // most compressive (most negative)
  a.sigma_3 = e[dim - 1]; // least compressive
  return a;
}

namespace
{
template <int dim>
bool invert(const Tensor<dim>& a, Tensor<dim>& inv)
{
  if constexpr (dim == 2)
  {
    const double det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if (std::abs(det) < 1e-300)
      return false;
    inv = {{{a[1][1] / det, -a[0][1] / det}, {-a[1][0] / det, a[0][0] / det}}};
  }
  else
  {
    const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                       a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                       a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if (std::abs(det) < 1e-300)
      return false;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
      {
        const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
        inv[i][j] = (a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1]) / det;
      }
  }
  return true;
}

template <int dim>
void select(const ParticleSnapshot<dim>& sim, const Vec<dim>& centre, double diameter,
            std::vector<Vec<dim>>& x, std::vector<Vec<dim>>& v)
{
  const double R2 = 0.25 * diameter * diameter;
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
    if (norm_squared(sim.positions()[i] - centre) <= R2)
    {
      x.push_back(sim.positions()[i]);
      v.push_back(sim.velocities()[i]);
    }
}
} // namespace

template <int dim>
Tensor<dim> best_fit_velocity_gradient(const std::vector<Vec<dim>>& x,
                                       const std::vector<Vec<dim>>& v)
{
  const std::size_t n = x.size();
  if (n < static_cast<std::size_t>(dim + 1))
    throw std::invalid_argument("best-fit strain rate needs at least dim + 1 particles");
  Vec<dim> xm{}, vm{};
  for (std::size_t k = 0; k < n; ++k)
  {
    xm += x[k];
    vm += v[k];
  }
  xm *= 1.0 / n;
  vm *= 1.0 / n;
  // dz/dL = 0 (eq. 2.20): L A = B with A = sum dx dx^T, B = sum dv dx^T.
  Tensor<dim> A{}, B{}, Ai, L{};
  for (std::size_t k = 0; k < n; ++k)
  {
    const Vec<dim> dx = x[k] - xm, dv = v[k] - vm;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
      {
        A[i][j] += dx[i] * dx[j];
        B[i][j] += dv[i] * dx[j];
      }
  }
  if (!invert<dim>(A, Ai))
    throw std::invalid_argument("best-fit strain rate: particles are collinear");
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j)
      for (int k = 0; k < dim; ++k)
        L[i][j] += B[i][k] * Ai[k][j];
  return L;
}

template <int dim>
Tensor<dim> best_fit_velocity_gradient(const ParticleSnapshot<dim>& sim,
                                       const Vec<dim>& centre, double diameter,
                                       std::size_t* n_used)
{
  std::vector<Vec<dim>> x, v;
  select(sim, centre, diameter, x, v);
  if (n_used)
    *n_used = x.size();
  return best_fit_velocity_gradient<dim>(x, v);
}

template <int dim>
Tensor<dim> delaunay_velocity_gradient(const std::vector<Vec<dim>>& x,
                                       const std::vector<Vec<dim>>& v,
                                       std::size_t* n_simplices)
{
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  Tensor<dim> sum{};
  double volume = 0;
  std::size_t count = 0;
  // One simplex: L = sum_k v_k (x) grad N_k; grad N_k V = a_k of eq. 2.17.
  auto add_simplex = [&](const std::array<std::size_t, dim + 1>& idx)
  {
    Tensor<dim> J, Ji;
    for (int c = 0; c < dim; ++c)
      for (int r = 0; r < dim; ++r)
        J[r][c] = x[idx[c + 1]][r] - x[idx[0]][r];
    double det;
    if constexpr (dim == 2)
      det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    else
      det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
            J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
            J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    const double vol = std::abs(det) / (dim == 2 ? 2.0 : 6.0);
    if (vol <= 0 || !invert<dim>(J, Ji))
      return;
    // Rows of J^{-1} are the gradients of N_1..N_dim; N_0 = 1 - sum.
    std::array<Vec<dim>, dim + 1> grad;
    grad[0] = Vec<dim>{};
    for (int k = 1; k <= dim; ++k)
    {
      for (int j = 0; j < dim; ++j)
        grad[k][j] = Ji[k - 1][j];
      grad[0] -= grad[k];
    }
    for (int k = 0; k <= dim; ++k)
      for (int i = 0; i < dim; ++i)
        for (int j = 0; j < dim; ++j)
          sum[i][j] += vol * v[idx[k]][i] * grad[k][j];
    volume += vol;
    ++count;
  };
  if constexpr (dim == 2)
  {
    using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::size_t, K>;
    using Tds = CGAL::Triangulation_data_structure_2<Vb>;
    using DT = CGAL::Delaunay_triangulation_2<K, Tds>;
    std::vector<std::pair<K::Point_2, std::size_t>> pts;
    for (std::size_t k = 0; k < x.size(); ++k)
      pts.push_back({K::Point_2(x[k][0], x[k][1]), k});
    DT dt(pts.begin(), pts.end());
    for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
      add_simplex({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  }
  else
  {
    using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::size_t, K>;
    using Tds = CGAL::Triangulation_data_structure_3<Vb>;
    using DT = CGAL::Delaunay_triangulation_3<K, Tds>;
    std::vector<std::pair<K::Point_3, std::size_t>> pts;
    for (std::size_t k = 0; k < x.size(); ++k)
      pts.push_back({K::Point_3(x[k][0], x[k][1], x[k][2]), k});
    DT dt(pts.begin(), pts.end());
    for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
      add_simplex({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(),
                   c->vertex(3)->info()});
  }
  if (n_simplices)
    *n_simplices = count;
  if (volume <= 0)
    throw std::invalid_argument(
        "Delaunay strain rate: no simplex in the averaging volume");
  for (auto& row : sum)
    for (auto& s : row)
      s /= volume;
  return sum;
}

template <int dim>
Tensor<dim> delaunay_velocity_gradient(const ParticleSnapshot<dim>& sim,
                                       const Vec<dim>& centre, double diameter,
                                       std::size_t* n_simplices)
{
  std::vector<Vec<dim>> x, v;
  select(sim, centre, diameter, x, v);
  return delaunay_velocity_gradient<dim>(x, v, n_simplices);
}

template <int dim>
Spin<dim> average_rotation(const ParticleSnapshot<dim>& sim, const Vec<dim>& centre,
                           double R)
{
  Spin<dim> w{};
  double weights = 0;
  for (std::size_t p = 0; p < sim.n_particles(); ++p)
  {
    const double r = sim.radii()[p];
    const Vec<dim> dvec = sim.positions()[p] - centre;
    const double d = norm(dvec);
    if (d + R <= r)
    {
      w += sim.spins()[p]; // the whole circle lies in the particle
      weights += 1.0;
      continue;
    }
    if (d >= R + r || d + r <= R || d == 0.0)
      continue; // no intersection
    const double cb = std::clamp((R * R + d * d - r * r) / (2 * R * d), -1.0, 1.0);
    const double beta = std::acos(cb);  // half the intersecting angle alpha
    const Vec<dim> ra = (R / d) * dvec; // centre -> representative intersect point
    const Vec<dim> rpi = ra - dvec;     // particle centre -> that point
    Vec<dim> vi;
    if constexpr (dim == 2)
      vi = sim.velocities()[p] + cross(sim.spins()[p], rpi); // eq. 2.21
    else
      vi = sim.velocities()[p] + cross(sim.spins()[p], rpi);
    const auto wi = (1.0 / (R * R)) * cross(ra, vi);       // eq. 2.22
    const double weight = dim == 2 ? 2 * beta / (2 * M_PI) // eq. 2.23
                                   : 0.5 * (1 - cb); // cap area fraction, see the header
    w += (dim == 2 ? 1.0 : 1.5) * weight * wi;
    weights += weight;
  }
  // Mean over the covered part of the circle: eq. 2.23 divides by the full
  // circle, which equals the weight sum only where particles cover it.
  if (weights > 0)
    w *= 1.0 / weights;
  return w;
}

template <int dim>
std::vector<GridAverage<dim>> map_to_grid(const ParticleSnapshot<dim>& sim,
                                          const Vec<dim>& lo, const Vec<dim>& hi,
                                          double spacing, double diameter)
{
  std::vector<GridAverage<dim>> out;
  std::array<int, 3> n{1, 1, 1};
  for (int d = 0; d < dim; ++d)
    n[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / spacing)) + 1);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        GridAverage<dim> g;
        const std::array<int, 3> ijk{i, j, k};
        for (int d = 0; d < dim; ++d)
        {
          const double extra = (hi[d] - lo[d]) - (n[d] - 1) * spacing; // centre the grid
          g.point[d] = lo[d] + 0.5 * extra + ijk[d] * spacing;
        }
        g.stress = average_stress<dim>(sim, g.point, diameter);
        try
        {
          g.velocity_gradient = best_fit_velocity_gradient<dim>(sim, g.point, diameter);
        }
        catch (const std::invalid_argument&)
        {
          // too few particles: leave zero
        }
        g.rotation = average_rotation<dim>(sim, g.point, 0.5 * diameter);
        g.solid_fraction = g.stress.volume / ball_volume<dim>(0.5 * diameter);
        out.push_back(g);
      }
  return out;
}

template <int dim>
void write_grid_csv(const std::string& path, const std::vector<GridAverage<dim>>& g)
{
  AtomicFile out(path);
  out << "# averages at grid points; stress in kPa, compression negative; velocity "
         "gradient "
         "L_ij = dv_i/dx_j [1/s]; rotation = averaged angular velocity [rad/s]\n";
  const char* ax = "xyz";
  for (int d = 0; d < dim; ++d)
    out << ax[d] << ',';
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j)
      out << "sigma_" << ax[i] << ax[j] << "_kPa,";
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j)
      out << "L_" << ax[i] << ax[j] << ',';
  out << (dim == 2 ? "rotation_z," : "rotation_x,rotation_y,rotation_z,");
  out << "skew_kPa,sigma_1_kPa,sigma_3_kPa,solid_fraction,n_contacts\n";
  out << std::setprecision(8);
  for (const auto& p : g)
  {
    for (int d = 0; d < dim; ++d)
      out << p.point[d] << ',';
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        out << 1e-3 * p.stress.sigma[i][j] << ',';
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        out << p.velocity_gradient[i][j] << ',';
    if constexpr (dim == 2)
      out << p.rotation << ',';
    else
      out << p.rotation[0] << ',' << p.rotation[1] << ',' << p.rotation[2] << ',';
    out << 1e-3 * p.stress.skew << ',' << 1e-3 * p.stress.sigma_1 << ','
        << 1e-3 * p.stress.sigma_3 << ',' << p.solid_fraction << ','
        << p.stress.n_contacts << '\n';
  }
  out.commit();
}

template <int dim>
void write_grid_vtu(const std::string& path, const std::vector<GridAverage<dim>>& g)
{
  AtomicFile out(path);
  const std::size_t n = g.size();
  out << std::setprecision(8);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">\n"
      << "<UnstructuredGrid><Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n
      << "\">\n"
      << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
  for (const auto& p : g)
    out << p.point[0] << ' ' << p.point[1] << ' ' << (dim == 3 ? p.point[2] : 0.0)
        << '\n';
  out << "</DataArray></Points>\n<Cells>\n<DataArray type=\"Int64\" "
         "Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    out << i << '\n';
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    out << i + 1 << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    out << "1\n";
  out << "</DataArray>\n</Cells>\n<PointData>\n";
  out << "<DataArray type=\"Float64\" Name=\"stress_kPa\" NumberOfComponents=\"9\" "
         "format=\"ascii\">\n";
  for (const auto& p : g)
  {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out << (i < dim && j < dim ? 1e-3 * p.stress.sigma[i][j] : 0.0) << ' ';
    out << '\n';
  }
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity_gradient\" "
         "NumberOfComponents=\"9\" format=\"ascii\">\n";
  for (const auto& p : g)
  {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out << (i < dim && j < dim ? p.velocity_gradient[i][j] : 0.0) << ' ';
    out << '\n';
  }
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"rotation\" "
         "NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : g)
    out << spin_component(p.rotation, 0) << ' ' << spin_component(p.rotation, 1) << ' '
        << spin_component(p.rotation, 2) << '\n';
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"skew_stress_kPa\" "
         "format=\"ascii\">\n";
  for (const auto& p : g)
    out << 1e-3 * p.stress.skew << '\n';
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"solid_fraction\" "
         "format=\"ascii\">\n";
  for (const auto& p : g)
    out << p.solid_fraction << '\n';
  out << "</DataArray>\n</PointData>\n</Piece></UnstructuredGrid>\n</VTKFile>\n";
  out.commit();
}

template <int dim>
std::vector<AsymmetryRow> stress_asymmetry_study(const ParticleSnapshot<dim>& sim,
                                                 const Vec<dim>& lo, const Vec<dim>& hi,
                                                 const std::vector<double>& ratios)
{
  double d50 = 0;
  {
    std::vector<double> d(sim.radii().begin(), sim.radii().end());
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    d50 = 2 * d[d.size() / 2];
  }
  // Candidate centres and their band indicator (mean spin magnitude nearby).
  std::vector<Vec<dim>> centres;
  std::vector<double> spin;
  const double margin = 2.5 * d50;
  std::array<int, 3> n{1, 1, 1};
  for (int d = 0; d < dim; ++d)
    n[d] = std::max(1, static_cast<int>((hi[d] - lo[d] - 2 * margin) / d50) + 1);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        Vec<dim> c;
        const std::array<int, 3> ijk{i, j, k};
        for (int d = 0; d < dim; ++d)
          c[d] = n[d] == 1 ? 0.5 * (lo[d] + hi[d]) : lo[d] + margin + ijk[d] * d50;
        double s = 0;
        int cnt = 0;
        for (std::size_t p = 0; p < sim.n_particles(); ++p)
          if (norm_squared(sim.positions()[p] - c) < 4 * d50 * d50)
          {
            s += spin_norm(sim.spins()[p]);
            ++cnt;
          }
        if (cnt == 0)
          continue;
        centres.push_back(c);
        spin.push_back(s / cnt);
      }
  std::vector<std::size_t> order(centres.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](auto a, auto b) { return spin[a] > spin[b]; });
  const std::size_t n_in = std::max<std::size_t>(1, order.size() / 5);
  const std::size_t n_out = std::max<std::size_t>(1, 2 * order.size() / 5);
  std::vector<AsymmetryRow> rows;
  // Medians: in small circles sigma_3 can come close to zero, and a mean of
  // the ratios would be dominated by those few circles.
  auto median = [](std::vector<double> v)
  {
    if (v.empty())
      return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  for (double ratio : ratios)
  {
    AsymmetryRow row{ratio, 0, 0, 0, 0, 0, 0};
    auto collect = [&](std::size_t idx, std::vector<double>& s1, std::vector<double>& s3)
    {
      const auto a = average_stress<dim>(sim, centres[idx], ratio * d50);
      if (a.n_contacts == 0 || a.sigma_1 == 0 || a.sigma_3 == 0)
        return;
      s1.push_back(a.skew / std::abs(a.sigma_1));
      s3.push_back(a.skew / std::abs(a.sigma_3));
    };
    std::vector<double> i1, i3, o1, o3;
    for (std::size_t k = 0; k < n_in && k < order.size(); ++k)
      collect(order[k], i1, i3);
    for (std::size_t k = 0; k < n_out && k < order.size(); ++k)
      collect(order[order.size() - 1 - k], o1, o3);
    row.inside_s_sigma1 = median(i1);
    row.inside_s_sigma3 = median(i3);
    row.outside_s_sigma1 = median(o1);
    row.outside_s_sigma3 = median(o3);
    row.n_inside = i1.size();
    row.n_outside = o1.size();
    rows.push_back(row);
  }
  return rows;
}

#define COSSERAT_DEM_INSTANTIATE(D)                                                      \
  template double ball_intersection_volume<D>(double, double, double);                   \
  template std::array<double, D> symmetric_eigenvalues<D>(const Tensor<D>&);             \
  template StressAverage<D> average_stress(const ParticleSnapshot<D>&, const Vec<D>&,    \
                                           double);                                      \
  template Tensor<D> best_fit_velocity_gradient<D>(const ParticleSnapshot<D>&,           \
                                                   const Vec<D>&, double, std::size_t*); \
  template Tensor<D> best_fit_velocity_gradient<D>(const std::vector<Vec<D>>&,           \
                                                   const std::vector<Vec<D>>&);          \
  template Tensor<D> delaunay_velocity_gradient<D>(const ParticleSnapshot<D>&,           \
                                                   const Vec<D>&, double, std::size_t*); \
  template Tensor<D> delaunay_velocity_gradient<D>(                                      \
      const std::vector<Vec<D>>&, const std::vector<Vec<D>>&, std::size_t*);             \
  template Spin<D> average_rotation(const ParticleSnapshot<D>&, const Vec<D>&, double);  \
  template std::vector<GridAverage<D>> map_to_grid(                                      \
      const ParticleSnapshot<D>&, const Vec<D>&, const Vec<D>&, double, double);         \
  template void write_grid_csv(const std::string&, const std::vector<GridAverage<D>>&);  \
  template void write_grid_vtu(const std::string&, const std::vector<GridAverage<D>>&);  \
  template std::vector<AsymmetryRow> stress_asymmetry_study(                             \
      const ParticleSnapshot<D>&, const Vec<D>&, const Vec<D>&,                          \
      const std::vector<double>&);
COSSERAT_DEM_INSTANTIATE(2)
COSSERAT_DEM_INSTANTIATE(3)
} // namespace cosserat::dem
