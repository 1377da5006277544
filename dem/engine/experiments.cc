#include "dem/engine/experiments.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <unordered_map>

namespace cosserat::dem
{
namespace
{
using Clock = std::chrono::steady_clock;

/// Access to the box of walls made by add_box_walls.
template <int dim>
struct Box
{
  Simulation<dim>& s;
  static constexpr int axial = dim - 1;
  double lo(int d) const { return s.walls()[2 * d].point[d]; }
  double hi(int d) const { return s.walls()[2 * d + 1].point[d]; }
  double extent(int d) const { return hi(d) - lo(d); }
  /// Area of the walls normal to axis d (2D: per unit thickness).
  double area(int d) const
  {
    double a = 1;
    for (int e = 0; e < dim; ++e)
      if (e != d)
        a *= extent(e);
    return a;
  }
  /// Compressive stress on wall k [Pa], positive in compression.
  double wall_stress(int k, double a) const
  {
    const auto& wl = s.walls()[k];
    return -dot(wl.force, wl.normal) / a;
  }
  double wall_stress(int k) const { return wall_stress(k, area(k / 2)); }
};

/// Servo of eq. 2.14: the normal speed of wall k that moves its stress to
/// the target; the tangential part of its velocity is kept.
template <int dim>
void servo(Simulation<dim>& s, int k, double target, double area,
           const ExperimentParameters& p)
{
  auto& wl = s.walls()[k];
  const double sigma = -dot(wl.force, wl.normal) / area;
  double v = p.max_wall_velocity;
  if (wl.stiffness > 0)
  {
    // Eq. 2.14 with the gain from the wall's current contact stiffness, plus
    // an integral part that learns the speed a dilating sample needs. A wall
    // moving at v for one step changes its force by (k dt + b) v: the
    // springs by k v dt, the dashpots at once by b v. Without b the gain was
    // too high where b/dt exceeds k (small steps): the wall chattered at
    // its speed limit, two steps per period, 8 % off its stress.
    const double dt = s.time_step();
    const double proportional =
        p.servo_alpha * area * (target - sigma) / (wl.stiffness * dt + wl.damping);
    wl.servo_integral =
        std::clamp(wl.servo_integral + p.servo_integral_gain * proportional,
                   -p.max_wall_velocity, p.max_wall_velocity);
    v = proportional + wl.servo_integral;
  }
  v = std::clamp(v, -p.max_wall_velocity, p.max_wall_velocity);
  const Vec<dim> tangential = wl.velocity - dot(wl.velocity, wl.normal) * wl.normal;
  wl.velocity = tangential + v * wl.normal;
}

template <int dim>
double boundary_volume_impl(const Simulation<dim>& sim, double lo, double hi)
{
  constexpr int a = dim - 1;
  const std::size_t n = sim.n_particles();
  if (n == 0 || !(hi > lo))
    return 0.0;
  double d_mean = 0;
  for (double r : sim.radii())
    d_mean += 2 * r;
  d_mean /= n;
  const std::size_t slabs = std::max<std::size_t>(1, std::lround((hi - lo) / d_mean));
  const double h = (hi - lo) / slabs;
  std::vector<double> left(slabs, 1e300), right(slabs, -1e300);
  for (std::size_t i = 0; i < n; ++i)
  {
    // Every slab the ball reaches into.
    const double t0 = (sim.positions()[i][a] - sim.radii()[i] - lo) / h,
                 t1 = (sim.positions()[i][a] + sim.radii()[i] - lo) / h;
    const std::size_t k0 =
        std::min(slabs - 1, static_cast<std::size_t>(std::max(0.0, t0)));
    const std::size_t k1 =
        std::min(slabs - 1, static_cast<std::size_t>(std::max(0.0, t1)));
    for (std::size_t k = k0; k <= k1; ++k)
    {
      left[k] = std::min(left[k], sim.positions()[i][0] - sim.radii()[i]);
      right[k] = std::max(right[k], sim.positions()[i][0] + sim.radii()[i]);
    }
  }
  double area = 0;
  for (std::size_t k = 0; k < slabs; ++k)
    if (right[k] > left[k])
      area += (right[k] - left[k]) * h;
  if constexpr (dim == 3)
    area *= sim.walls()[3].point[1] - sim.walls()[2].point[1];
  return area;
}
} // namespace

template <int dim>
double boundary_ball_volume(const Simulation<dim>& sim, double lo, double hi)
{
  return boundary_volume_impl<dim>(sim, lo, hi);
}

namespace
{
template <int dim>
double solid_volume(const Simulation<dim>& s)
{
  double v = 0;
  for (double r : s.radii())
    v += ball_volume<dim>(r);
  return v;
}

/// Progress line with strain, steps per second and remaining time.
class Progress
{
public:
  Progress(const std::function<void(const std::string&)>& out, double interval)
      : out(out), interval(interval), start(Clock::now()), last(start)
  {
  }
  void report(const std::string& stage, unsigned long long steps, double strain,
              double target, const std::string& extra = "", bool force = false)
  {
    if (!out)
      return;
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last).count() < interval)
      return;
    const double dt_wall = std::chrono::duration<double>(now - last).count();
    const double rate = (steps - last_steps) / std::max(dt_wall, 1e-9);
    std::ostringstream s;
    s << stage << ": strain " << std::fixed << std::setprecision(4) << strain;
    if (target > 0)
      s << " / " << target;
    s << ", step " << steps << ", " << std::setprecision(0) << rate << " steps/s";
    if (target > 0 && strain > 0)
    {
      const double elapsed = std::chrono::duration<double>(now - stage_start).count();
      const double eta = elapsed * (target - strain) / strain;
      s << ", ETA " << std::setprecision(0) << eta << " s";
    }
    if (!extra.empty())
      s << ", " << extra;
    out(s.str());
    last = now;
    last_steps = steps;
  }
  void new_stage(unsigned long long steps)
  {
    stage_start = Clock::now();
    last_steps = steps;
  }
  double seconds() const
  {
    return std::chrono::duration<double>(Clock::now() - start).count();
  }

private:
  std::function<void(const std::string&)> out;
  double interval;
  Clock::time_point start, last, stage_start = Clock::now();
  unsigned long long last_steps = 0;
};

template <int dim>
Vec<dim> unit(int d)
{
  Vec<dim> e{};
  e[d] = 1.0;
  return e;
}

/// Sample generation, common to both tests: the box, the radius expansion
/// and the start of the isotropic stage in @p st.
template <int dim>
void generate_sample(Simulation<dim>& sim, const ExperimentParameters& p,
                     const ExperimentObserver<dim>& obs, ExperimentState& st)
{
  const auto& g = p.generation;
  auto& summary = st.summary;
  // Box extents: width 1, height aspect, depth from the mean diameter.
  const double solid = drawn_solid_volume<dim>(g);
  Vec<dim> size;
  if constexpr (dim == 2)
  {
    size = box_size_for<2>(solid, g.pore_ratio, {{1.0, p.aspect_ratio}});
  }
  else
  {
    const double depth = p.depth_in_diameters * 2 * g.mean_radius;
    const double wh = solid * (1 + g.pore_ratio) / depth; // width * height
    const double width = std::sqrt(wh / p.aspect_ratio);
    size = Vec<3>{{width, depth, p.aspect_ratio * width}};
  }
  add_box_walls<dim>(sim, Vec<dim>{}, size);
  // Particles further than a box size away are lost.
  Vec<dim> lo, hi;
  for (int d = 0; d < dim; ++d)
  {
    lo[d] = -size[d] - 1.0 * size[Box<dim>::axial];
    hi[d] = 2 * size[d] + 1.0 * size[Box<dim>::axial];
  }
  sim.set_domain_limits(lo, hi);
  st.friction = sim.contact.friction;
  sim.contact.friction = p.generation_friction;
  summary.generation =
      generate_by_radius_expansion<dim>(sim, Vec<dim>{}, size, g, obs.progress, obs.poll);
  summary.n_particles = sim.n_particles();
  summary.time_step = sim.time_step();
  if (obs.snapshot)
    obs.snapshot(sim, "generated", 0);
  if (obs.progress)
  {
    std::ostringstream s;
    s << "generated " << sim.n_particles() << " particles, pore ratio "
      << summary.generation.pore_ratio << ", unbalanced force ratio "
      << summary.generation.unbalanced_ratio << ", time step " << sim.time_step() << " s";
    obs.progress(s.str());
  }
  st.phase = ExperimentPhase::isotropic;
  st.stage_start = sim.step_count;
  summary.isotropic_converged = false;
}

/// Isotropic servo loading (the plane-strain walls of 3D stay fixed), from
/// the step in @p st to convergence or the step limit.
template <int dim>
void isotropic_stage(Simulation<dim>& sim, const ExperimentParameters& p,
                     const ExperimentObserver<dim>& obs, ExperimentState& st,
                     Progress& prog)
{
  const auto& g = p.generation;
  auto& summary = st.summary;
  Box<dim> box{sim};
  std::vector<int> servo_walls;
  for (int d = 0; d < dim; ++d)
    if (!(dim == 3 && d == 1))
      servo_walls.insert(servo_walls.end(), {2 * d, 2 * d + 1});
  prog.new_stage(sim.step_count);
  const unsigned long long start = st.stage_start;
  while (sim.step_count - start < p.max_isotropic_steps)
  {
    for (int k : servo_walls)
      servo(sim, k, p.confining_stress, box.area(k / 2), p);
    sim.step();
    if ((sim.step_count - start) % 200 == 0)
    {
      double worst = 0;
      for (int k : servo_walls)
        worst = std::max(worst, std::abs(box.wall_stress(k) - p.confining_stress) /
                                    p.confining_stress);
      const double ub = sim.unbalanced_force_ratio();
      std::ostringstream extra;
      extra << "stress error " << std::setprecision(3) << worst << ", unbalanced " << ub;
      prog.report("isotropic", sim.step_count, 0, 0, extra.str());
      if (worst < p.stress_tolerance && ub < g.unbalanced_force_threshold)
      {
        summary.isotropic_converged = true;
        break;
      }
    }
    if (obs.safe_point)
      obs.safe_point(sim, st);
  }
  summary.isotropic_steps = sim.step_count - start;
  for (auto& wl : sim.walls())
    wl.velocity = Vec<dim>{};
  sim.contact.friction = st.friction;
  if (obs.snapshot)
    obs.snapshot(sim, "isotropic", 0);
}

template <int dim>
TestRow make_row(Simulation<dim>& sim, const std::string& stage)
{
  TestRow row;
  row.stage = stage;
  row.step = sim.step_count;
  row.time = sim.time;
  row.kinetic_energy = sim.kinetic_energy();
  row.unbalanced_ratio = sim.unbalanced_force_ratio();
  row.coordination = sim.n_particles() ? 2.0 * sim.n_contacts() / sim.n_particles() : 0;
  return row;
}
} // namespace

template <int dim>
std::vector<int> find_boundary_balls(const Simulation<dim>& sim)
{
  const std::size_t n = sim.n_particles();
  std::vector<double> lo(n, 1e300), hi(n, -1e300);
  for (const auto& c : sim.contacts())
  {
    const double off = c.point[0] - sim.positions()[c.i][0];
    lo[c.i] = std::min(lo[c.i], off);
    hi[c.i] = std::max(hi[c.i], off);
    if (c.j >= 0)
    {
      const double offj = c.point[0] - sim.positions()[c.j][0];
      lo[c.j] = std::min(lo[c.j], offj);
      hi[c.j] = std::max(hi[c.j], offj);
    }
  }
  double centre = 0;
  for (const auto& x : sim.positions())
    centre += x[0];
  centre /= std::max<std::size_t>(n, 1);
  std::vector<int> side(n, 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double tol = 1e-3 * sim.radii()[i];
    if (sim.positions()[i][0] > centre && hi[i] <= tol)
      side[i] = 1; // nothing touches its outer half
    else if (sim.positions()[i][0] < centre && lo[i] >= -tol)
      side[i] = -1;
  }
  // Rattlers inside the sample also have all their contacts on one side;
  // keep only balls that no other ball shadows on the way out along x.
  double r_max = 0;
  for (double r : sim.radii())
    r_max = std::max(r_max, r);
  const double bin = 2 * r_max;
  Vec<dim> tlo;
  for (int d = 1; d < dim; ++d)
    tlo[d] = 1e300;
  for (const auto& x : sim.positions())
    for (int d = 1; d < dim; ++d)
      tlo[d] = std::min(tlo[d], x[d]);
  auto key = [&](long a, long b) { return a * 1000003L + b; };
  auto bin_of = [&](const Vec<dim>& x, int d)
  { return static_cast<long>(std::floor((x[d] - tlo[d]) / bin)); };
  std::unordered_map<long, std::vector<std::uint32_t>> bins;
  for (std::size_t i = 0; i < n; ++i)
    bins[key(bin_of(sim.positions()[i], 1), dim == 3 ? bin_of(sim.positions()[i], 2) : 0)]
        .push_back(static_cast<std::uint32_t>(i));
  for (std::size_t i = 0; i < n; ++i)
  {
    if (side[i] == 0)
      continue;
    const long b1 = bin_of(sim.positions()[i], 1),
               b2 = dim == 3 ? bin_of(sim.positions()[i], 2) : 0;
    bool shadowed = false;
    for (long d1 = -1; d1 <= 1 && !shadowed; ++d1)
      for (long d2 = (dim == 3 ? -1 : 0); d2 <= (dim == 3 ? 1 : 0) && !shadowed; ++d2)
      {
        const auto it = bins.find(key(b1 + d1, b2 + d2));
        if (it == bins.end())
          continue;
        for (std::uint32_t j : it->second)
        {
          if (j == i || side[i] * (sim.positions()[j][0] - sim.positions()[i][0]) <= 0)
            continue;
          double t2 = 0;
          for (int d = 1; d < dim; ++d)
            t2 += (sim.positions()[j][d] - sim.positions()[i][d]) *
                  (sim.positions()[j][d] - sim.positions()[i][d]);
          const double reach = 0.5 * (sim.radii()[i] + sim.radii()[j]);
          if (t2 < reach * reach)
          {
            shadowed = true;
            break;
          }
        }
      }
    if (shadowed)
      side[i] = 0;
  }
  return side;
}

template <int dim>
std::vector<double> tributary_boundary_forces(const Simulation<dim>& sim, double pressure,
                                              double axial_lo, double axial_hi)
{
  const std::size_t n = sim.n_particles();
  std::vector<double> f(n, 0.0);
  if (n == 0)
    return f;
  double d_mean = 0, centre = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    d_mean += 2 * sim.radii()[i];
    centre += sim.positions()[i][0];
  }
  d_mean /= n;
  centre /= n;
  constexpr int a = dim - 1;
  // Strips (2D) or tiles (3D) of the side, about half a diameter wide.
  const double h = 0.5 * d_mean;
  const long na = std::max(1L, static_cast<long>(std::ceil((axial_hi - axial_lo) / h)));
  const double ha = (axial_hi - axial_lo) / na;
  double ylo = 0, yhi = 0;
  long ny = 1;
  double hy = 1.0; // 2D: unit thickness
  if constexpr (dim == 3)
  {
    ylo = 1e300;
    yhi = -1e300;
    for (const auto& x : sim.positions())
    {
      ylo = std::min(ylo, x[1]);
      yhi = std::max(yhi, x[1]);
    }
    ny = std::max(1L, static_cast<long>(std::ceil((yhi - ylo) / h)));
    hy = (yhi - ylo) / ny;
  }
  for (int s : {1, -1})
  {
    // The outermost ball over each tile carries the pressure on that tile.
    std::vector<long> owner(na * ny, -1);
    std::vector<double> reach(na * ny, -1e300);
    for (std::size_t i = 0; i < n; ++i)
    {
      if (s * (sim.positions()[i][0] - centre) <= 0)
        continue;
      const double out = s * sim.positions()[i][0] + sim.radii()[i];
      const long a0 =
          std::max(0L, static_cast<long>(std::floor(
                           (sim.positions()[i][a] - sim.radii()[i] - axial_lo) / ha)));
      const long a1 = std::min(
          na - 1, static_cast<long>(std::floor(
                      (sim.positions()[i][a] + sim.radii()[i] - axial_lo) / ha)));
      long y0 = 0, y1 = 0;
      if constexpr (dim == 3)
      {
        y0 = std::max(0L, static_cast<long>(std::floor(
                              (sim.positions()[i][1] - sim.radii()[i] - ylo) / hy)));
        y1 = std::min(ny - 1, static_cast<long>(std::floor(
                                  (sim.positions()[i][1] + sim.radii()[i] - ylo) / hy)));
      }
      for (long ia = a0; ia <= a1; ++ia)
        for (long iy = y0; iy <= y1; ++iy)
        {
          // Only tiles whose centre the ball covers across the side.
          const double ca = axial_lo + (ia + 0.5) * ha;
          double t2 = (ca - sim.positions()[i][a]) * (ca - sim.positions()[i][a]);
          if constexpr (dim == 3)
          {
            const double cy = ylo + (iy + 0.5) * hy;
            t2 += (cy - sim.positions()[i][1]) * (cy - sim.positions()[i][1]);
          }
          if (t2 > sim.radii()[i] * sim.radii()[i])
            continue;
          const long k = ia * ny + iy;
          if (out > reach[k])
          {
            reach[k] = out;
            owner[k] = static_cast<long>(i);
          }
        }
    }
    for (long k = 0; k < na * ny; ++k)
      if (owner[k] >= 0)
        f[owner[k]] -= s * pressure * ha * hy;
  }
  return f;
}

namespace
{
/// Lateral loads of the stress boundary at @p pressure (the boundary force
/// law of @p p) on the particles between the axial walls at lo and hi.
template <int dim>
void apply_stress_boundary(Simulation<dim>& sim, const ExperimentParameters& p,
                           double pressure, double lo, double hi)
{
  if (p.boundary_force == BoundaryForce::tributary_area)
  {
    const auto f = tributary_boundary_forces(sim, pressure, lo, hi);
    for (std::size_t i = 0; i < sim.n_particles(); ++i)
    {
      sim.external_forces()[i] = Vec<dim>{};
      sim.external_forces()[i][0] = f[i];
    }
    return;
  }
  const auto side = find_boundary_balls(sim);
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    const double load = dim == 3 ? pressure * M_PI * sim.radii()[i] * sim.radii()[i]
                                 : pressure * 2 * sim.radii()[i]; // eq. 2.15
    sim.external_forces()[i] = Vec<dim>{};
    sim.external_forces()[i][0] = -side[i] * load;
  }
}
} // namespace

template <int dim>
ExperimentSummary run_biaxial_test(Simulation<dim>& sim, const ExperimentParameters& p,
                                   const ExperimentObserver<dim>& obs,
                                   const ExperimentState* resume)
{
  Progress prog(obs.progress, p.progress_interval);
  ExperimentState st;
  if (resume)
    st = *resume;
  else
    generate_sample(sim, p, obs, st);
  auto& summary = st.summary;
  Box<dim> box{sim};
  constexpr int a = Box<dim>::axial;
  const bool loading = st.phase == ExperimentPhase::loading;
  if (!loading)
  {
    isotropic_stage(sim, p, obs, st, prog);
    st.h0 = box.extent(a);
  }
  const double h0 = st.h0;
  const bool balls = p.lateral_boundary == LateralBoundary::boundary_balls;
  if (balls)
    sim.walls()[0].active = sim.walls()[1].active = false;
  // Sample width from the outermost particles (stress boundary) or the walls.
  auto width = [&]()
  {
    if (!balls)
      return box.extent(0);
    double l = 1e300, h = -1e300;
    for (std::size_t i = 0; i < sim.n_particles(); ++i)
    {
      l = std::min(l, sim.positions()[i][0] - sim.radii()[i]);
      h = std::max(h, sim.positions()[i][0] + sim.radii()[i]);
    }
    return h - l;
  };
  if (!loading)
  {
    st.w_start = width();
    st.solid = solid_volume(sim);
    // Stress boundary: the volume from the boundary balls (slabs), not from
    // the outer extent, which counts a sliding block as dilation.
    st.v_start = balls ? boundary_ball_volume(sim, box.lo(a), box.hi(a)) : 0.0;
  }
  const double w_start = st.w_start, solid = st.solid, v_start = st.v_start;
  auto record = [&](const std::string& stage)
  {
    TestRow row = make_row(sim, stage);
    const double hh = box.extent(a), ww = width();
    row.eps_axial = (hh - h0) / h0;
    row.eps_lateral = (ww - w_start) / w_start;
    row.eps_vol = row.eps_axial + row.eps_lateral;
    double area_axial = ww, area_lateral = hh;
    double volume = ww * hh;
    if (balls)
    {
      volume = boundary_ball_volume(sim, box.lo(a), box.hi(a));
      row.eps_vol = volume / v_start - 1.0;
      // The mean width change that gives this volume at this height.
      row.eps_lateral = (1.0 + row.eps_vol) / (1.0 + row.eps_axial) - 1.0;
      if constexpr (dim == 3)
        volume /= box.extent(1); // times the depth below
    }
    if constexpr (dim == 3)
    {
      area_axial *= box.extent(1);
      area_lateral *= box.extent(1);
      volume *= box.extent(1);
      row.sigma_plane =
          -0.5 * (box.wall_stress(2, ww * hh) + box.wall_stress(3, ww * hh));
    }
    row.sigma_axial = -0.5 * (box.wall_stress(2 * a, area_axial) +
                              box.wall_stress(2 * a + 1, area_axial));
    if (balls)
    {
      // The load the boundary balls actually carry, over the side area: less
      // than P where the boundary balls leave gaps along the side.
      double push = 0;
      for (const auto& fe : sim.external_forces())
        push += std::abs(fe[0]);
      row.sigma_lateral = -0.5 * push / area_lateral;
    }
    else
      row.sigma_lateral =
          -0.5 * (box.wall_stress(0, area_lateral) + box.wall_stress(1, area_lateral));
    row.servo_error = -row.sigma_lateral / p.confining_stress - 1.0;
    row.pore_ratio = volume / solid - 1.0;
    if (obs.row)
      obs.row(row);
  };
  auto apply_boundary_forces = [&]()
  { apply_stress_boundary(sim, p, p.confining_stress, box.lo(a), box.hi(a)); };
  // Rows by strain: densely over the start of loading (the initial
  // stiffness), then every output_strain_interval.
  auto row_interval = [&](double strain)
  {
    return p.dense_output_strain_interval > 0 && strain < p.dense_output_strain - 1e-12
               ? std::min(p.dense_output_strain_interval, p.output_strain_interval)
               : p.output_strain_interval;
  };
  if (!loading)
  {
    // Axial loading: the lower wall is fixed, the upper one moves at constant
    // speed after its start (below).
    sim.walls()[2 * a].velocity = Vec<dim>{};
    sim.walls()[2 * a + 1].velocity = Vec<dim>{};
    if (balls)
      apply_boundary_forces();
    record("axial");
    st.phase = ExperimentPhase::loading;
    st.stage_start = sim.step_count;
    st.next_row = row_interval(0.0);
    st.next_snap = p.snapshot_strain_interval;
    st.snap = 1;
  }
  prog.new_stage(sim.step_count);
  const unsigned long long start = st.stage_start;
  double &next_row = st.next_row, &next_snap = st.next_snap;
  unsigned int& snap = st.snap;
  for (;;)
  {
    // The axial wall's speed, ramped from rest over axial_start_steps (from
    // the step count, so that a resumed test takes the same speeds).
    const double ramp =
        p.axial_start_steps == 0
            ? 1.0
            : std::min(1.0, static_cast<double>(sim.step_count - start + 1) /
                                p.axial_start_steps);
    sim.walls()[2 * a + 1].velocity =
        (ramp * p.strain_rate * h0) * sim.walls()[2 * a + 1].normal;
    if (balls)
      apply_boundary_forces();
    else
    {
      for (int k : {0, 1})
        servo(sim, k, p.confining_stress, box.area(0), p);
    }
    sim.step();
    const double strain = (h0 - box.extent(a)) / h0;
    prog.report(balls ? "axial (stress boundary)" : "axial", sim.step_count, strain,
                p.final_strain);
    if (strain >= next_row - 1e-12)
    {
      record("axial");
      next_row += row_interval(next_row);
    }
    if (p.snapshot_strain_interval > 0 && strain >= next_snap && obs.snapshot)
    {
      obs.snapshot(sim, "axial", snap++);
      next_snap += p.snapshot_strain_interval;
    }
    st.strain = strain;
    if (strain >= p.final_strain)
    {
      prog.report(balls ? "axial (stress boundary)" : "axial", sim.step_count, strain,
                  p.final_strain, "done", true);
      break;
    }
    if (obs.safe_point)
      obs.safe_point(sim, st);
  }
  if (obs.snapshot)
    obs.snapshot(sim, "final", snap);
  summary.loading_steps = sim.step_count - start;
  summary.wall_seconds = prog.seconds();
  return summary;
}

template <int dim>
IsotropicCompression isotropic_compression(Simulation<dim>& sim,
                                           const ExperimentParameters& p,
                                           double final_stress, LateralBoundary lateral)
{
  Box<dim> box{sim};
  constexpr int a = Box<dim>::axial;
  const bool balls = lateral == LateralBoundary::boundary_balls;
  // Servo walls: all but the plane-strain pair (3D); with the stress
  // boundary only the axial pair, the lateral walls are switched off.
  std::vector<int> servo_walls;
  for (int d = 0; d < dim; ++d)
    if (!(dim == 3 && d == 1) && !(balls && d == 0))
      servo_walls.insert(servo_walls.end(), {2 * d, 2 * d + 1});
  if (balls)
    sim.walls()[0].active = sim.walls()[1].active = false;
  // The volume as the biaxial test measures it with this boundary.
  auto volume = [&]()
  {
    if (balls)
      return boundary_ball_volume(sim, box.lo(a), box.hi(a));
    double v = 1;
    for (int d = 0; d < dim; ++d)
      v *= box.extent(d);
    return v;
  };
  double last_error = 0, last_unbalanced = 0;
  auto settle = [&](double stress)
  {
    const unsigned long long start = sim.step_count;
    bool converged = false;
    while (sim.step_count - start < p.max_isotropic_steps && !converged)
    {
      if (balls)
        apply_stress_boundary(sim, p, stress, box.lo(a), box.hi(a));
      for (int k : servo_walls)
        servo(sim, k, stress, box.area(k / 2), p);
      sim.step();
      if ((sim.step_count - start) % 200 == 0)
      {
        double worst = 0;
        for (int k : servo_walls)
          worst = std::max(worst, std::abs(box.wall_stress(k) - stress) / stress);
        last_error = worst;
        last_unbalanced = sim.unbalanced_force_ratio();
        converged = worst < p.stress_tolerance &&
                    last_unbalanced < p.generation.unbalanced_force_threshold;
      }
    }
    for (auto& wl : sim.walls())
      wl.velocity = Vec<dim>{};
    return std::make_pair(converged, sim.step_count - start);
  };
  IsotropicCompression out;
  // At the start stress first: the stress boundary replaces the walls.
  const auto first = settle(p.confining_stress);
  out.volume_start = volume();
  const auto second = settle(final_stress);
  out.volume_end = volume();
  out.eps_vol = out.volume_end / out.volume_start - 1.0;
  out.converged = first.first && second.first;
  out.stress_error = last_error;
  out.unbalanced_ratio = last_unbalanced;
  out.steps = first.second + second.second;
  return out;
}

template <int dim>
ExperimentSummary
run_simple_shear_test(Simulation<dim>& sim, const ExperimentParameters& p,
                      const ExperimentObserver<dim>& obs, const ExperimentState* resume)
{
  Progress prog(obs.progress, p.progress_interval);
  ExperimentState st;
  if (resume)
    st = *resume;
  else
    generate_sample(sim, p, obs, st);
  auto& summary = st.summary;
  Box<dim> box{sim};
  constexpr int a = Box<dim>::axial;
  const bool loading = st.phase == ExperimentPhase::loading;
  if (!loading)
  {
    isotropic_stage(sim, p, obs, st, prog);
    st.h0 = box.extent(a);
    st.width = box.extent(0);
    st.bottom = box.lo(a);
    st.area_top = st.width;
    if constexpr (dim == 3)
      st.area_top *= box.extent(1);
    // Side walls pivot about their lower ends.
    for (int k : {0, 1})
    {
      sim.walls()[k].pivot = sim.walls()[k].point;
      sim.walls()[k].pivot[a] = st.bottom;
      sim.walls()[k].velocity = Vec<dim>{};
    }
    st.solid = solid_volume(sim);
    st.gamma = 0;
  }
  const double h0 = st.h0, width = st.width, bottom = st.bottom, area_top = st.area_top;
  const double solid = st.solid;
  auto top_height = [&]() { return sim.walls()[2 * a + 1].point[a] - bottom; };
  double& gamma = st.gamma;
  auto record = [&]()
  {
    TestRow row = make_row(sim, "shear");
    const double hh = top_height();
    row.gamma = gamma;
    row.eps_axial = (hh - h0) / h0;
    row.eps_vol = row.eps_axial; // the parallelogram keeps its width
    const auto& top = sim.walls()[2 * a + 1];
    row.sigma_axial = dot(top.force, top.normal) / area_top;
    row.tau = -top.force[0] / area_top;
    row.servo_error = -row.sigma_axial / p.confining_stress - 1.0;
    double volume = width * hh;
    if constexpr (dim == 3)
      volume *= box.extent(1);
    row.pore_ratio = volume / solid - 1.0;
    if (obs.row)
      obs.row(row);
  };
  if (!loading)
  {
    record();
    st.phase = ExperimentPhase::loading;
    st.stage_start = sim.step_count;
    st.next_row = p.output_strain_interval;
    st.next_snap = p.snapshot_strain_interval;
    st.snap = 1;
  }
  prog.new_stage(sim.step_count);
  const unsigned long long start = st.stage_start;
  double &next_row = st.next_row, &next_snap = st.next_snap;
  unsigned int& snap = st.snap;
  const double dt = sim.time_step();
  for (;;)
  {
    // theta = atan(gamma), gamma = rate * t: d theta/dt = rate / (1 + gamma^2).
    const double om = p.strain_rate / (1 + gamma * gamma);
    for (int k : {0, 1})
    {
      if constexpr (dim == 2)
        sim.walls()[k].angular_velocity = -om; // tops tilt towards +x
      else
        sim.walls()[k].angular_velocity = Vec<3>{{0, om, 0}};
    }
    auto& top = sim.walls()[2 * a + 1];
    top.velocity = (p.strain_rate * top_height()) * unit<dim>(0) +
                   dot(top.velocity, top.normal) * top.normal;
    servo(sim, 2 * a + 1, p.confining_stress, area_top, p);
    sim.step();
    gamma += p.strain_rate * dt;
    prog.report("simple shear", sim.step_count, gamma, p.final_strain);
    if (gamma >= next_row - 1e-12)
    {
      record();
      next_row += p.output_strain_interval;
    }
    if (p.snapshot_strain_interval > 0 && gamma >= next_snap && obs.snapshot)
    {
      obs.snapshot(sim, "shear", snap++);
      next_snap += p.snapshot_strain_interval;
    }
    st.strain = gamma;
    if (gamma >= p.final_strain)
    {
      prog.report("simple shear", sim.step_count, gamma, p.final_strain, "done", true);
      break;
    }
    if (obs.safe_point)
      obs.safe_point(sim, st);
  }
  if (obs.snapshot)
    obs.snapshot(sim, "final", snap);
  summary.loading_steps = sim.step_count - start;
  summary.wall_seconds = prog.seconds();
  return summary;
}

template ExperimentSummary run_biaxial_test(Simulation<2>&, const ExperimentParameters&,
                                            const ExperimentObserver<2>&,
                                            const ExperimentState*);
template ExperimentSummary run_biaxial_test(Simulation<3>&, const ExperimentParameters&,
                                            const ExperimentObserver<3>&,
                                            const ExperimentState*);
template ExperimentSummary run_simple_shear_test(Simulation<2>&,
                                                 const ExperimentParameters&,
                                                 const ExperimentObserver<2>&,
                                                 const ExperimentState*);
template ExperimentSummary run_simple_shear_test(Simulation<3>&,
                                                 const ExperimentParameters&,
                                                 const ExperimentObserver<3>&,
                                                 const ExperimentState*);
template IsotropicCompression isotropic_compression(Simulation<2>&,
                                                    const ExperimentParameters&, double,
                                                    LateralBoundary);
template IsotropicCompression isotropic_compression(Simulation<3>&,
                                                    const ExperimentParameters&, double,
                                                    LateralBoundary);
template std::vector<double> tributary_boundary_forces(const Simulation<2>&, double,
                                                       double, double);
template std::vector<double> tributary_boundary_forces(const Simulation<3>&, double,
                                                       double, double);
template double boundary_ball_volume(const Simulation<2>&, double, double);
template double boundary_ball_volume(const Simulation<3>&, double, double);
template std::vector<int> find_boundary_balls(const Simulation<2>&);
template std::vector<int> find_boundary_balls(const Simulation<3>&);
} // namespace cosserat::dem
