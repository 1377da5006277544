#pragma once
/**
 * @file
 * The fixes of the element tests (fix.h): the servo of eq. 2.14 on walls,
 * the stress boundary of boundary balls (eq. 2.15) and the radius expansion
 * of the sample generation (seed §2.2.1), and the box of walls they act on.
 */

#include "dem/engine/fix.h"
#include "dem/engine/simulation.h"

#include <functional>
#include <string>
#include <vector>

namespace cosserat::dem
{
/// The box of walls made by add_box_walls: wall 2d at the low side of axis
/// d, wall 2d + 1 at the high side.
template <int dim>
struct BoxWalls
{
  const Simulation<dim>& s;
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

/// Gains of the servo (see ExperimentParameters).
struct ServoGains
{
  double alpha = 0.3;         ///< relaxation factor of eq. 2.14 [-]
  double integral_gain = 0.2; ///< integral part per step [-]
  double max_velocity = 1.0;  ///< speed limit [m/s]
};

/**
 * The speed of eq. 2.14 for a boundary of @p area [m^2] whose stress is
 * @p stress_error short of its target [Pa] (positive: move towards the
 * sample), with the gain from
 * the @p stiffness [N/m] and @p damping [N s/m] of its contacts: a boundary
 * moving at v for one step changes its force by (k dt + b) v. @p integral
 * holds the integral part between calls [m/s]. No contacts: the speed
 * limit, towards the sample. Clamped to the speed limit [m/s].
 */
double servo_speed(double area, double stress_error, double stiffness, double damping,
                   double dt, double& integral, const ServoGains& g);

/**
 * The servo of eq. 2.14 on some walls: at the start of every step each
 * wall's normal speed is set from the error of its stress against the
 * target, with the gain from the stiffness and dashpots of its current
 * contacts, plus an integral part kept in Wall::servo_integral; the
 * tangential part of its velocity is kept.
 */
template <int dim>
class ServoFix : public Fix<dim>
{
public:
  /// Area of a wall [m^2] at the start of a step.
  using Area = std::function<double(const Simulation<dim>&)>;
  struct Target
  {
    unsigned int wall;
    Area area;
  };
  ServoFix(const ServoGains& gains, double stress, std::vector<Target> targets)
      : gains(gains), stress(stress), targets(std::move(targets))
  {
  }
  std::string name() const override { return "servo"; }
  void initial_integrate(Simulation<dim>& sim) override;
  /// The target stress, compression positive [Pa].
  void set_stress(double s) { stress = s; }
  double target_stress() const { return stress; }

  /// The servo of eq. 2.14 on wall @p k at @p target over @p area, once.
  static void apply(Simulation<dim>& sim, unsigned int k, double target, double area,
                    const ServoGains& g);

private:
  ServoGains gains;
  double stress;
  std::vector<Target> targets;
};

/// Forces on the boundary balls of the stress boundary.
enum class BoundaryForce
{
  seed, ///< F = P pi r^2 (3D), P 2r (2D) on the balls of find_boundary_balls (eq. 2.15)
  tributary_area ///< the outermost ball over each tile of the side carries P times the
                 ///< tile area
};

/**
 * The stress boundary of seed §2.2.2: at the start of every step the
 * lateral (axis 0) loads of the chosen law are put on the particles as
 * external forces, between the axial walls 2(dim-1) and 2(dim-1) + 1.
 */
template <int dim>
class StressBoundaryFix : public Fix<dim>
{
public:
  StressBoundaryFix(double pressure, BoundaryForce law) : pressure(pressure), law(law) {}
  std::string name() const override { return "stress boundary"; }
  void initial_integrate(Simulation<dim>& sim) override;
  void set_pressure(double p) { pressure = p; }

  /// The loads at @p pressure between the axial positions lo and hi, once.
  static void apply(Simulation<dim>& sim, double pressure, BoundaryForce law, double lo,
                    double hi);

private:
  double pressure;
  BoundaryForce law;
};

/**
 * The radius expansion of the sample generation: start() multiplies every
 * radius by @p growth and stops the particles; then, after every @p
 * steps_per_stage steps (end_of_step), the next of @p stages expansions
 * follows, until all are done. @p progress (may be empty) hears of each
 * finished stage.
 */
template <int dim>
class RadiusExpansionFix : public Fix<dim>
{
public:
  RadiusExpansionFix(double growth, unsigned int stages, unsigned int steps_per_stage,
                     std::function<void(unsigned int, unsigned int)> progress = {})
      : growth(growth), stages(stages), steps_per_stage(steps_per_stage),
        progress(std::move(progress))
  {
  }
  std::string name() const override { return "radius expansion"; }
  /// The first expansion.
  void start(Simulation<dim>& sim);
  bool wants_end_of_step() const override { return true; }
  void end_of_step(Simulation<dim>& sim) override;

private:
  void expand(Simulation<dim>& sim);
  double growth;
  unsigned int stages, steps_per_stage;
  std::function<void(unsigned int, unsigned int)> progress;
  unsigned int stage = 0, steps_in_stage = 0;
};

/// Particles on the lateral boundaries (seed §2.2.2): all their contact
/// points lie in the inner half towards the sample's centre line along axis
/// 0, and (so that rattlers inside are not loaded) no other particle lies
/// further out within half their radii sum across. Returns +1/-1 per particle
/// for the high/low side, 0 inside.
template <int dim>
std::vector<int> find_boundary_balls(const Simulation<dim>& sim);

/// Stress boundary by tributary areas: each side (x above or below the
/// centre) is cut into tiles about half a mean diameter wide between the
/// axial walls at @p axial_lo and @p axial_hi (3D: also across the depth);
/// the outermost ball covering a tile's centre carries @p pressure times the
/// tile area, so the loads sum to the pressure times the side area.
/// Returns the x force per particle [N].
template <int dim>
std::vector<double> tributary_boundary_forces(const Simulation<dim>& sim, double pressure,
                                              double axial_lo, double axial_hi);
} // namespace cosserat::dem
