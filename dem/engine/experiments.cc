#include "dem/engine/experiments.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace cosserat::dem
{
void ProgressLine::report(const std::string& stage, unsigned long long steps,
                          double value, double target, const std::string& extra,
                          bool force)
{
  if (!out)
    return;
  const auto now = Clock::now();
  if (!force && std::chrono::duration<double>(now - last).count() < interval)
    return;
  const double dt_wall = std::chrono::duration<double>(now - last).count();
  std::ostringstream s;
  s << stage << ": " << quantity << ' ';
  if (unit.empty())
    s << std::fixed << std::setprecision(4);
  else
    s << std::setprecision(4);
  s << value;
  if (target > 0)
    s << " / " << target;
  s << unit << ", step " << steps;
  if (steps > last_steps && dt_wall > 0)
    s << ", " << std::fixed << std::setprecision(0) << (steps - last_steps) / dt_wall
      << " steps/s";
  if (target > 0 && value < target && value > stage_value)
  {
    const double elapsed = std::chrono::duration<double>(now - stage_start).count();
    const double eta = elapsed * (target - value) / (value - stage_value);
    s << ", ETA " << std::fixed << std::setprecision(0) << eta << " s";
  }
  if (!extra.empty())
    s << ", " << extra;
  out(s.str());
  last = now;
  last_steps = steps;
}

void ProgressLine::new_stage(unsigned long long steps, double value)
{
  stage_start = last = Clock::now();
  last_steps = steps;
  stage_value = value;
}

double ProgressLine::seconds() const
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

namespace
{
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

template <int dim>
Vec<dim> unit(int d)
{
  Vec<dim> e{};
  e[d] = 1.0;
  return e;
}

template <int dim>
ServoGains servo_gains(const ExperimentParameters& p)
{
  return {p.servo_alpha, p.servo_integral_gain, p.max_wall_velocity};
}

/// The servo of walls @p walls at @p stress, each over the area of its own
/// pair of box walls.
template <int dim>
std::shared_ptr<ServoFix<dim>> box_servo(const ExperimentParameters& p, double stress,
                                         const std::vector<int>& walls)
{
  std::vector<typename ServoFix<dim>::Target> t;
  for (int k : walls)
    t.push_back({static_cast<unsigned int>(k),
                 [k](const Simulation<dim>& s) { return BoxWalls<dim>{s}.area(k / 2); }});
  return std::make_shared<ServoFix<dim>>(servo_gains<dim>(p), stress, std::move(t));
}

/// The walls the isotropic stage controls: all but the plane-strain pair
/// (3D), and without the lateral pair where the stress boundary replaces it.
template <int dim>
std::vector<int> isotropic_servo_walls(bool without_lateral)
{
  std::vector<int> w;
  for (int d = 0; d < dim; ++d)
    if (!(dim == 3 && d == 1) && !(without_lateral && d == 0))
    {
      w.push_back(2 * d);
      w.push_back(2 * d + 1);
    }
  return w;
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

/// Sample generation, common to both tests: the box, the radius expansion
/// and the start of the isotropic stage in the state.
template <int dim>
class GenerationStage : public Stage<dim>
{
public:
  std::string name() const override { return "generation"; }
  ExperimentPhase phase() const override { return ExperimentPhase::generation; }
  void run(StageContext<dim>& c) override
  {
    Simulation<dim>& sim = c.sim;
    const auto& p = c.p;
    const auto& obs = c.obs;
    auto& st = c.st;
    const auto& g = p.generation;
    auto& summary = st.summary;
    const Vec<dim> size = element_test_box<dim>(p);
    add_box_walls<dim>(sim, Vec<dim>{}, size);
    if (p.periodic_lateral)
      for (int d = 0; d < dim - 1; ++d)
      {
        // The lateral walls mark the period and are switched off.
        sim.set_periodic(d, 0.0, size[d]);
        sim.walls()[2 * d].active = sim.walls()[2 * d + 1].active = false;
      }
    // Particles further than a box size away are lost.
    Vec<dim> lo, hi;
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = -size[d] - 1.0 * size[BoxWalls<dim>::axial];
      hi[d] = 2 * size[d] + 1.0 * size[BoxWalls<dim>::axial];
    }
    sim.set_domain_limits(lo, hi);
    st.friction = sim.contact.friction;
    sim.contact.friction = p.generation_friction;
    summary.generation = generate_by_radius_expansion<dim>(sim, Vec<dim>{}, size, g,
                                                           obs.progress, obs.poll);
    summary.n_particles = sim.n_particles();
    summary.time_step = sim.time_step();
    if (obs.snapshot)
      obs.snapshot(sim, "generated", 0);
    if (!summary.generation.relaxed && obs.warning)
    {
      std::ostringstream s;
      s << "the sample generation stopped at its relaxation limit ('Sample/Maximum "
           "relaxation steps' = "
        << g.max_relaxation_steps << ") before the packing was static: unbalanced force "
        << "ratio " << summary.generation.unbalanced_ratio << " (threshold "
        << g.unbalanced_force_threshold << "); the isotropic stage starts from a moving "
        << "packing";
      obs.warning(s.str());
    }
    if (obs.progress)
    {
      std::ostringstream s;
      s << "generated " << sim.n_particles() << " particles, pore ratio "
        << summary.generation.pore_ratio << ", unbalanced force ratio "
        << summary.generation.unbalanced_ratio << ", time step " << sim.time_step()
        << " s";
      obs.progress(s.str());
    }
    st.phase = ExperimentPhase::isotropic;
    st.stage_start = sim.step_count;
    summary.isotropic_converged = false;
  }
};

/// Isotropic servo loading (the plane-strain walls of 3D stay fixed), from
/// the step in the state to convergence or the step limit. The particle
/// rotations are measured from its end.
template <int dim>
class IsotropicStage : public Stage<dim>
{
public:
  std::string name() const override { return "isotropic"; }
  ExperimentPhase phase() const override { return ExperimentPhase::isotropic; }
  void run(StageContext<dim>& c) override
  {
    Simulation<dim>& sim = c.sim;
    const auto& p = c.p;
    const auto& obs = c.obs;
    auto& st = c.st;
    const auto& g = p.generation;
    auto& summary = st.summary;
    const BoxWalls<dim> box{sim};
    // A periodic sample is compressed by its axial walls alone.
    const std::vector<int> servo_walls = isotropic_servo_walls<dim>(p.periodic_lateral);
    sim.add_fix(box_servo<dim>(p, p.confining_stress, servo_walls));
    c.progress.new_stage(sim.step_count);
    const unsigned long long start = st.stage_start;
    while (sim.step_count - start < p.max_isotropic_steps)
    {
      sim.step();
      if ((sim.step_count - start) % 200 == 0)
      {
        double worst = 0;
        for (int k : servo_walls)
          worst = std::max(worst, std::abs(box.wall_stress(k) - p.confining_stress) /
                                      p.confining_stress);
        const double ub = sim.unbalanced_force_ratio();
        std::ostringstream extra;
        extra << "stress error " << std::setprecision(3) << worst << ", unbalanced "
              << ub;
        c.progress.report("isotropic", sim.step_count, 0, 0, extra.str());
        if (worst < p.stress_tolerance && ub < g.unbalanced_force_threshold)
        {
          summary.isotropic_converged = true;
          break;
        }
      }
      if (obs.safe_point)
        obs.safe_point(sim, st);
    }
    sim.remove_fix("servo");
    summary.isotropic_steps = sim.step_count - start;
    for (auto& wl : sim.walls())
      wl.velocity = Vec<dim>{};
    sim.contact.friction = st.friction;
    // The particle rotations count from the prepared sample.
    for (auto& th : sim.rotations())
      th = {};
    if (obs.snapshot)
      obs.snapshot(sim, "isotropic", 0);
  }
};

/// Axial loading of the biaxial test: the lower axial wall fixed, the upper
/// one at the strain rate after a linear start-up, the lateral stress kept
/// by servo walls or by the stress boundary.
template <int dim>
class AxialLoadingStage : public Stage<dim>
{
public:
  explicit AxialLoadingStage(LateralBoundary lateral) : lateral(lateral) {}
  std::string name() const override { return "axial loading"; }
  ExperimentPhase phase() const override { return ExperimentPhase::loading; }
  void run(StageContext<dim>& c) override
  {
    Simulation<dim>& sim = c.sim;
    const auto& p = c.p;
    const auto& obs = c.obs;
    auto& st = c.st;
    auto& summary = st.summary;
    const BoxWalls<dim> box{sim};
    constexpr int a = BoxWalls<dim>::axial;
    const bool fresh = st.phase != ExperimentPhase::loading;
    if (fresh)
      st.h0 = box.extent(a);
    const double h0 = st.h0;
    const bool balls = lateral == LateralBoundary::boundary_balls;
    if (balls)
      sim.walls()[0].active = sim.walls()[1].active = false;
    // Sample width from the outermost particles (stress boundary) or the walls.
    auto width = [&]()
    {
      if (!balls)
        return box.extent(0);
      double l = 1e300, h = -1e300;
      const auto x = sim.positions();
      const auto r = sim.radii();
      for (std::size_t i = 0; i < sim.n_particles(); ++i)
      {
        l = std::min(l, x[i][0] - r[i]);
        h = std::max(h, x[i][0] + r[i]);
      }
      return h - l;
    };
    if (fresh)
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
    // Rows by strain: densely over the start of loading (the initial
    // stiffness), then every output_strain_interval.
    auto row_interval = [&](double strain)
    {
      return p.dense_output_strain_interval > 0 && strain < p.dense_output_strain - 1e-12
                 ? std::min(p.dense_output_strain_interval, p.output_strain_interval)
                 : p.output_strain_interval;
    };
    if (fresh)
    {
      // Axial loading: the lower wall is fixed, the upper one moves at constant
      // speed after its start (below).
      sim.walls()[2 * a].velocity = Vec<dim>{};
      sim.walls()[2 * a + 1].velocity = Vec<dim>{};
      if (balls)
        StressBoundaryFix<dim>::apply(sim, p.confining_stress, p.boundary_force,
                                      box.lo(a), box.hi(a));
      record("axial");
      st.phase = ExperimentPhase::loading;
      st.stage_start = sim.step_count;
      st.next_row = row_interval(0.0);
      st.next_snap = p.snapshot_strain_interval;
      st.snap = 1;
    }
    // The lateral stress: the stress boundary, or the servo of the lateral
    // walls over the current lateral area.
    const char* fix_name = balls ? "stress boundary" : "servo";
    if (balls)
      sim.add_fix(
          std::make_shared<StressBoundaryFix<dim>>(p.confining_stress, p.boundary_force));
    else
      sim.add_fix(std::make_shared<ServoFix<dim>>(
          servo_gains<dim>(p), p.confining_stress,
          std::vector<typename ServoFix<dim>::Target>{
              {0, [](const Simulation<dim>& s) { return BoxWalls<dim>{s}.area(0); }},
              {1, [](const Simulation<dim>& s) { return BoxWalls<dim>{s}.area(0); }}}));
    c.progress.new_stage(sim.step_count, fresh ? 0.0 : st.strain);
    const unsigned long long start = st.stage_start;
    double &next_row = st.next_row, &next_snap = st.next_snap;
    unsigned int& snap = st.snap;
    const char* label = balls ? "axial (stress boundary)" : "axial";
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
      sim.step();
      const double strain = (h0 - box.extent(a)) / h0;
      {
        // The peak over every step: the wall stresses of the row (record).
        const double hh = box.extent(a), ww = width();
        double area_axial = ww, area_lateral = hh;
        if constexpr (dim == 3)
        {
          area_axial *= box.extent(1);
          area_lateral *= box.extent(1);
        }
        const double sa = -0.5 * (box.wall_stress(2 * a, area_axial) +
                                  box.wall_stress(2 * a + 1, area_axial));
        double sl = 0;
        if (balls)
        {
          for (const auto& fe : sim.external_forces())
            sl += std::abs(fe[0]);
          sl *= -0.5 / area_lateral;
        }
        else
          sl = -0.5 *
               (box.wall_stress(0, area_lateral) + box.wall_stress(1, area_lateral));
        if (std::abs(sa - sl) > summary.peak_stress)
        {
          summary.peak_stress = std::abs(sa - sl);
          summary.peak_strain = strain;
          summary.peak_ratio = sl != 0 ? sa / sl : 0.0;
        }
      }
      c.progress.report(label, sim.step_count, strain, p.final_strain);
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
        c.progress.report(label, sim.step_count, strain, p.final_strain, "done", true);
        break;
      }
      if (obs.safe_point)
        obs.safe_point(sim, st);
    }
    sim.remove_fix(fix_name);
    if (obs.snapshot)
      obs.snapshot(sim, "final", snap);
    summary.loading_steps = sim.step_count - start;
  }

private:
  LateralBoundary lateral;
};

/// Shear loading of the simple shear test: the side walls rotate about their
/// lower ends at a constant shear rate, the top wall follows them
/// horizontally and keeps the vertical stress (servo).
template <int dim>
class SimpleShearStage : public Stage<dim>
{
public:
  std::string name() const override { return "simple shear"; }
  ExperimentPhase phase() const override { return ExperimentPhase::loading; }
  void run(StageContext<dim>& c) override
  {
    Simulation<dim>& sim = c.sim;
    const auto& p = c.p;
    const auto& obs = c.obs;
    auto& st = c.st;
    auto& summary = st.summary;
    const BoxWalls<dim> box{sim};
    constexpr int a = BoxWalls<dim>::axial;
    const bool fresh = st.phase != ExperimentPhase::loading;
    if (fresh)
    {
      st.h0 = box.extent(a);
      st.width = box.extent(0);
      st.bottom = box.lo(a);
      st.area_top = st.width;
      if constexpr (dim == 3)
        st.area_top *= box.extent(1);
      // Side walls pivot about their lower ends.
      for (int k : {0, 1})
      {
        auto& wl = sim.walls()[k];
        wl.pivot = wl.point;
        wl.pivot[a] = st.bottom;
        wl.velocity = Vec<dim>{};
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
    if (fresh)
    {
      record();
      st.phase = ExperimentPhase::loading;
      st.stage_start = sim.step_count;
      st.next_row = p.output_strain_interval;
      st.next_snap = p.snapshot_strain_interval;
      st.snap = 1;
    }
    // The top wall keeps the vertical stress over its constant area.
    sim.add_fix(std::make_shared<ServoFix<dim>>(
        servo_gains<dim>(p), p.confining_stress,
        std::vector<typename ServoFix<dim>::Target>{
            {2 * a + 1, [area_top](const Simulation<dim>&) { return area_top; }}}));
    c.progress.new_stage(sim.step_count, gamma);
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
      sim.step();
      gamma += p.strain_rate * dt;
      {
        // The peak over every step: the top wall's stresses of the row.
        const double sv = dot(top.force, top.normal) / area_top;
        const double tau = -top.force[0] / area_top;
        if (std::abs(tau) > summary.peak_stress)
        {
          summary.peak_stress = std::abs(tau);
          summary.peak_strain = gamma;
          summary.peak_ratio = sv != 0 ? std::abs(tau / sv) : 0.0;
        }
      }
      c.progress.report("simple shear", sim.step_count, gamma, p.final_strain);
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
        c.progress.report("simple shear", sim.step_count, gamma, p.final_strain, "done",
                          true);
        break;
      }
      if (obs.safe_point)
        obs.safe_point(sim, st);
    }
    sim.remove_fix("servo");
    if (obs.snapshot)
      obs.snapshot(sim, "final", snap);
    summary.loading_steps = sim.step_count - start;
  }
};

/// Shear of a periodic layer between rough layers of fixed particles.
template <int dim>
class PeriodicShearStage : public Stage<dim>
{
public:
  std::string name() const override { return "periodic shear"; }
  ExperimentPhase phase() const override { return ExperimentPhase::loading; }
  void run(StageContext<dim>& c) override
  {
    Simulation<dim>& sim = c.sim;
    const auto& p = c.p;
    const auto& obs = c.obs;
    auto& st = c.st;
    auto& summary = st.summary;
    const BoxWalls<dim> box{sim};
    constexpr int a = dim - 1;
    const std::size_t n = sim.n_particles();
    const auto r = sim.radii();
    double d_mean = 0;
    for (double ri : r)
      d_mean += 2 * ri;
    d_mean /= std::max<std::size_t>(1, n);
    auto fixed = sim.fixed_particles();
    const bool fresh = st.phase != ExperimentPhase::loading;
    // Local damping opposes the absolute velocities: in shear it drags the
    // layer's mean flow towards rest and pins the shear at the moving layer.
    sim.contact.local_damping = p.shear_local_damping;
    // The layers: marked fixed at the start; the top one is above the middle.
    const double middle = 0.5 * (box.lo(a) + box.hi(a));
    if (fresh)
    {
      const double t = p.rough_layer_thickness * d_mean;
      for (std::size_t i = 0; i < n; ++i)
      {
        const double xa = sim.positions()[i][a];
        if (xa < box.lo(a) + t || xa > box.hi(a) - t)
        {
          fixed[i] = 1;
          sim.velocities()[i] = Vec<dim>{};
          sim.spins()[i] = Spin<dim>{};
        }
      }
      for (int k : {2 * a, 2 * a + 1})
      {
        sim.walls()[k].active = false;
        sim.walls()[k].velocity = Vec<dim>{};
      }
      // The layers' forces without the walls.
      sim.compute_forces();
    }
    std::vector<std::uint32_t> top, bottom;
    double top_y = 0, bottom_y = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (fixed[i])
      {
        const bool up = sim.positions()[i][a] > middle;
        (up ? top : bottom).push_back(static_cast<std::uint32_t>(i));
        (up ? top_y : bottom_y) += sim.positions()[i][a];
      }
    if (top.empty() || bottom.empty())
      throw InstabilityError("the periodic shear test found no rough layer (no particle "
                             "within the rough layer thickness of a wall)");
    top_y /= top.size();
    bottom_y /= bottom.size();
    double area = 1;
    for (int d = 0; d < dim - 1; ++d)
      area *= sim.period(d);
    double solid = 0;
    for (double ri : r)
      solid += ball_volume<dim>(ri);
    if (fresh)
    {
      st.layer_gap0 = top_y - bottom_y;
      st.layer_lift = 0;
      st.layer_integral = 0;
      st.gamma = 0;
      st.h0 = st.layer_gap0;
      for (auto& th : sim.rotations())
        th = {};
      if (obs.snapshot)
        obs.snapshot(sim, "shear start", 0);
    }
    const double h0 = st.layer_gap0;
    const ServoGains gains = servo_gains<dim>(p);
    const double u_dot = p.strain_rate * h0; // the top layer's speed along x
    // The force of the sample on the top layer (the contact forces on its
    // fixed particles).
    auto layer_force = [&]()
    {
      Vec<dim> f{};
      for (std::uint32_t i : top)
        f += sim.forces()[i];
      return f;
    };
    // The servo's gain: the stiffness and dashpots of the top layer's
    // contacts with the sample, updated every 200 steps.
    auto update_gain = [&]()
    {
      const ContactModel m = ContactModel::compose(sim.contact, dim);
      double k = 0, b = 0;
      for (const auto& ct : sim.contacts())
      {
        if (ct.j < 0 || fixed[ct.i] == fixed[ct.j])
          continue;
        const std::uint32_t layer = fixed[ct.i] ? ct.i : static_cast<std::uint32_t>(ct.j);
        if (sim.positions()[layer][a] < middle)
          continue;
        const double delta = r[ct.i] + r[ct.j] - norm(ct.separation);
        double kc = m.particle_pair.k_lin;
        if (m.normal == NormalLaw::hertz)
          kc = 2.0 * m.particle_pair.e_star *
               std::sqrt(r[ct.i] * r[ct.j] / (r[ct.i] + r[ct.j]) * std::max(delta, 0.0));
        const std::uint32_t free =
            layer == ct.i ? static_cast<std::uint32_t>(ct.j) : ct.i;
        k += kc;
        b += 2 * m.particle_pair.zeta * std::sqrt(sim.masses()[free] * kc);
      }
      st.layer_k = k;
      st.layer_b = b;
    };
    auto record = [&]()
    {
      TestRow row = make_row(sim, "shear");
      const Vec<dim> f = layer_force();
      row.gamma = st.gamma;
      row.tau = -f[0] / area;
      row.sigma_axial = -f[a] / area;
      row.eps_axial = st.layer_lift / h0;
      row.eps_vol = row.eps_axial;
      row.servo_error = -row.sigma_axial / p.confining_stress - 1.0;
      row.pore_ratio = area * (h0 + st.layer_lift + d_mean) / solid - 1.0;
      if (obs.row)
        obs.row(row);
    };
    if (fresh)
    {
      update_gain();
      record();
      st.phase = ExperimentPhase::loading;
      st.stage_start = sim.step_count;
      st.next_row = p.output_strain_interval;
      st.next_snap = p.snapshot_strain_interval;
      st.snap = 1;
    }
    c.progress.new_stage(sim.step_count, st.gamma);
    const unsigned long long start = st.stage_start;
    const double dt = sim.time_step();
    for (;;)
    {
      // The servo of eq. 2.14 on the top layer's normal stress, with the
      // integral part, as ServoFix does for a wall.
      const Vec<dim> f = layer_force();
      const double sigma = f[a] / area; // compression positive
      const double vn = -servo_speed(area, p.confining_stress - sigma, st.layer_k,
                                     st.layer_b, dt, st.layer_integral, gains);
      // The top layer starts from rest over the start-up steps (a jump to
      // full speed sent a shock through the layer, tau/sigma 0.95 at once).
      const double ramp =
          p.axial_start_steps > 0
              ? std::min(1.0, static_cast<double>(sim.step_count - start + 1) /
                                  p.axial_start_steps)
              : 1.0;
      for (std::uint32_t i : top)
      {
        Vec<dim> u{};
        u[0] = ramp * u_dot;
        u[a] = vn;
        sim.velocities()[i] = u;
      }
      sim.step();
      st.layer_lift += vn * dt;
      st.gamma += ramp * p.strain_rate * dt;
      if ((sim.step_count - start) % 200 == 0)
        update_gain();
      {
        const Vec<dim> fl = layer_force();
        if (std::abs(fl[0]) / area > summary.peak_stress)
        {
          summary.peak_stress = std::abs(fl[0]) / area;
          summary.peak_strain = st.gamma;
          summary.peak_ratio = fl[a] != 0 ? std::abs(fl[0] / fl[a]) : 0.0;
        }
      }
      c.progress.report("periodic shear", sim.step_count, st.gamma, p.final_strain);
      if (st.gamma >= st.next_row - 1e-12)
      {
        record();
        st.next_row += p.output_strain_interval;
      }
      if (p.snapshot_strain_interval > 0 && st.gamma >= st.next_snap && obs.snapshot)
      {
        obs.snapshot(sim, "shear", st.snap++);
        st.next_snap += p.snapshot_strain_interval;
      }
      st.strain = st.gamma;
      if (st.gamma >= p.final_strain)
      {
        c.progress.report("periodic shear", sim.step_count, st.gamma, p.final_strain,
                          "done", true);
        break;
      }
      if (obs.safe_point)
        obs.safe_point(sim, st);
    }
    if (obs.snapshot)
      obs.snapshot(sim, "final", st.snap);
    summary.loading_steps = sim.step_count - start;
  }
};
} // namespace

template <int dim>
std::unique_ptr<Stage<dim>> generation_stage()
{
  return std::make_unique<GenerationStage<dim>>();
}

template <int dim>
std::unique_ptr<Stage<dim>> isotropic_stage()
{
  return std::make_unique<IsotropicStage<dim>>();
}

template <int dim>
std::unique_ptr<Stage<dim>> axial_loading_stage(LateralBoundary lateral)
{
  return std::make_unique<AxialLoadingStage<dim>>(lateral);
}

template <int dim>
std::unique_ptr<Stage<dim>> simple_shear_stage()
{
  return std::make_unique<SimpleShearStage<dim>>();
}

template <int dim>
ExperimentSummary run_stages(const std::vector<std::unique_ptr<Stage<dim>>>& stages,
                             Simulation<dim>& sim, const ExperimentParameters& p,
                             const ExperimentObserver<dim>& obs,
                             const ExperimentState* resume)
{
  ProgressLine progress(obs.progress, p.progress_interval);
  ExperimentState st;
  if (resume)
    st = *resume;
  StageContext<dim> c{sim, p, obs, st, progress};
  for (const auto& stage : stages)
    if (static_cast<int>(stage->phase()) >= static_cast<int>(st.phase))
      stage->run(c);
  st.summary.wall_seconds = progress.seconds();
  return st.summary;
}

template <int dim>
ExperimentSummary run_biaxial_test(Simulation<dim>& sim, const ExperimentParameters& p,
                                   const ExperimentObserver<dim>& obs,
                                   const ExperimentState* resume)
{
  std::vector<std::unique_ptr<Stage<dim>>> stages;
  stages.push_back(generation_stage<dim>());
  stages.push_back(isotropic_stage<dim>());
  stages.push_back(axial_loading_stage<dim>(p.lateral_boundary));
  return run_stages<dim>(stages, sim, p, obs, resume);
}

template <int dim>
Vec<dim> element_test_box(const ExperimentParameters& p)
{
  // Width 1, height aspect, depth from the mean diameter.
  const auto& g = p.generation;
  const double solid = drawn_solid_volume<dim>(g);
  if constexpr (dim == 2)
    return box_size_for<2>(solid, g.pore_ratio, {{{1.0, p.aspect_ratio}}});
  else
  {
    const double depth = p.depth_in_diameters * 2 * g.mean_radius;
    const double wh = solid * (1 + g.pore_ratio) / depth; // width * height
    const double width = std::sqrt(wh / p.aspect_ratio);
    return Vec<3>{{{width, depth, p.aspect_ratio * width}}};
  }
}

double minimum_period(const GenerationParameters& g)
{
  const double r_min = 2.0 * g.mean_radius / (1.0 + g.radius_ratio);
  const double r_max = g.radius_ratio * r_min;
  return 2 * (2 * r_max + 0.5 * r_min);
}

template <int dim>
std::unique_ptr<Stage<dim>> periodic_shear_stage()
{
  return std::make_unique<PeriodicShearStage<dim>>();
}

template <int dim>
ExperimentSummary
run_periodic_shear_test(Simulation<dim>& sim, const ExperimentParameters& p,
                        const ExperimentObserver<dim>& obs, const ExperimentState* resume)
{
  if (!p.periodic_lateral)
    throw std::invalid_argument("run_periodic_shear_test needs periodic_lateral");
  std::vector<std::unique_ptr<Stage<dim>>> stages;
  stages.push_back(generation_stage<dim>());
  stages.push_back(isotropic_stage<dim>());
  stages.push_back(periodic_shear_stage<dim>());
  return run_stages<dim>(stages, sim, p, obs, resume);
}

template <int dim>
ExperimentSummary
run_simple_shear_test(Simulation<dim>& sim, const ExperimentParameters& p,
                      const ExperimentObserver<dim>& obs, const ExperimentState* resume)
{
  std::vector<std::unique_ptr<Stage<dim>>> stages;
  stages.push_back(generation_stage<dim>());
  stages.push_back(isotropic_stage<dim>());
  stages.push_back(simple_shear_stage<dim>());
  return run_stages<dim>(stages, sim, p, obs, resume);
}

template <int dim>
IsotropicCompression isotropic_compression(Simulation<dim>& sim,
                                           const ExperimentParameters& p,
                                           double final_stress, LateralBoundary lateral)
{
  const BoxWalls<dim> box{sim};
  constexpr int a = BoxWalls<dim>::axial;
  const bool balls = lateral == LateralBoundary::boundary_balls;
  // Servo walls: all but the plane-strain pair (3D); with the stress
  // boundary only the axial pair, the lateral walls are switched off.
  const std::vector<int> servo_walls = isotropic_servo_walls<dim>(balls);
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
    // The stress boundary first, then the servo, at the start of each step.
    std::shared_ptr<StressBoundaryFix<dim>> boundary;
    if (balls)
    {
      boundary = std::make_shared<StressBoundaryFix<dim>>(stress, p.boundary_force);
      sim.add_fix(boundary);
    }
    sim.add_fix(box_servo<dim>(p, stress, servo_walls));
    const unsigned long long start = sim.step_count;
    bool converged = false;
    while (sim.step_count - start < p.max_isotropic_steps && !converged)
    {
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
    sim.remove_fix("servo");
    sim.remove_fix("stress boundary");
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

#define COSSERAT_DEM_INSTANTIATE(dim)                                                    \
  template std::unique_ptr<Stage<dim>> generation_stage<dim>();                          \
  template std::unique_ptr<Stage<dim>> isotropic_stage<dim>();                           \
  template std::unique_ptr<Stage<dim>> axial_loading_stage<dim>(LateralBoundary);        \
  template std::unique_ptr<Stage<dim>> simple_shear_stage<dim>();                        \
  template std::unique_ptr<Stage<dim>> periodic_shear_stage<dim>();                      \
  template Vec<dim> element_test_box<dim>(const ExperimentParameters&);                  \
  template ExperimentSummary run_periodic_shear_test(                                    \
      Simulation<dim>&, const ExperimentParameters&, const ExperimentObserver<dim>&,     \
      const ExperimentState*);                                                           \
  template ExperimentSummary run_stages(const std::vector<std::unique_ptr<Stage<dim>>>&, \
                                        Simulation<dim>&, const ExperimentParameters&,   \
                                        const ExperimentObserver<dim>&,                  \
                                        const ExperimentState*);                         \
  template ExperimentSummary run_biaxial_test(                                           \
      Simulation<dim>&, const ExperimentParameters&, const ExperimentObserver<dim>&,     \
      const ExperimentState*);                                                           \
  template ExperimentSummary run_simple_shear_test(                                      \
      Simulation<dim>&, const ExperimentParameters&, const ExperimentObserver<dim>&,     \
      const ExperimentState*);                                                           \
  template IsotropicCompression isotropic_compression(                                   \
      Simulation<dim>&, const ExperimentParameters&, double, LateralBoundary);           \
  template double boundary_ball_volume(const Simulation<dim>&, double, double);
COSSERAT_DEM_INSTANTIATE(2)
COSSERAT_DEM_INSTANTIATE(3)
#undef COSSERAT_DEM_INSTANTIATE
} // namespace cosserat::dem
