#pragma once
/**
 * @file
 * The element tests of seed §2.2 on the engine: the biaxial test with
 * servo-controlled walls (2.2.1) or with the stress boundary of boundary
 * balls (2.2.2), and the simple shear test with rotating side walls (2.2.3).
 *
 * Axes: in 2D x is lateral and y axial; in 3D x is lateral, y the plane
 * strain direction (two fixed walls) and z axial. Rows report stresses and
 * strains with compression negative (the continuum convention), in Pa and
 * as fractions.
 */

#include "dem/engine/fixes.h"
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::dem
{
/// How the lateral stress of the biaxial test is applied.
enum class LateralBoundary
{
  servo_walls,   ///< two walls driven by the servo of eq. 2.14
  boundary_balls ///< forces F = P pi r^2 (3D) or P 2r (2D) on boundary balls (eq. 2.15)
};

/// Controls of the tests.
struct ExperimentParameters
{
  GenerationParameters generation;
  /// Height over width of the sample [-].
  double aspect_ratio = 2.0;
  /// 3D: depth (plane-strain direction) in mean particle diameters [-].
  double depth_in_diameters = 5.0;
  /// Periodic boundaries along the lateral axes (x; 3D also y) instead of
  /// walls: the sample of the periodic shear test.
  bool periodic_lateral = false;
  /// Periodic shear: the particles whose centres lie within this many mean
  /// diameters of the bottom or top wall become the rough layers [-].
  double rough_layer_thickness = 1.0;
  /// Periodic shear: Cundall's local damping during the shear stage [-]
  /// (it acts on the absolute velocities, so it would drag the mean flow).
  double shear_local_damping = 0.0;
  /// Isotropic confining stress, magnitude [Pa] (the seed used 6000 kPa).
  double confining_stress = 6e6;
  /// Relaxation factor alpha of the servo (eq. 2.14), in (0, 1] [-].
  double servo_alpha = 0.3;
  /// Integral gain of the servo: each step the integral speed grows by this
  /// fraction of the proportional speed of eq. 2.14, so a steadily dilating
  /// sample is followed without the constant lag of a proportional servo;
  /// 0 = the seed's proportional servo [-].
  double servo_integral_gain = 0.2;
  /// Biaxial test: the axial wall accelerates linearly from rest to its speed
  /// over this many steps (0 = at once). A jump of the wall's speed asks the
  /// lateral servo for a step in speed that its integral part learns only in
  /// about 1/g steps; 1000 = 10/g at the default gain [-].
  unsigned int axial_start_steps = 1000;
  /// Largest servo wall speed [m/s].
  double max_wall_velocity = 1.0;
  /// Isotropic stage ends when every servo stress is within this relative
  /// error and the unbalanced force ratio is below the generation threshold [-].
  double stress_tolerance = 0.01;
  unsigned int max_isotropic_steps = 200000;
  /// Axial (or shear) strain rate, magnitude [1/s].
  double strain_rate = 0.5;
  /// Final axial (or shear) strain, magnitude [-].
  double final_strain = 0.1;
  /// A row is recorded every this much strain [-].
  double output_strain_interval = 1e-3;
  /// Dense rows at the start of loading: every this much strain up to
  /// dense_output_strain, for the fit of the initial stiffness [-].
  double dense_output_strain_interval = 1e-4;
  double dense_output_strain = 0.005;
  /// Particle/contact VTU files are written every this much strain (0 = only start and
  /// end) [-].
  double snapshot_strain_interval = 0.02;
  LateralBoundary lateral_boundary = LateralBoundary::servo_walls;
  BoundaryForce boundary_force = BoundaryForce::seed;
  /// Friction between particles during generation and isotropic loading [-].
  double generation_friction = 0.577;
  /// Seconds between progress lines.
  double progress_interval = 2.0;
};

/// One recorded state of a biaxial or simple shear test.
struct TestRow
{
  std::string stage;
  unsigned long long step = 0;
  double time = 0;
  double eps_axial = 0;   ///< (H - H0)/H0 (biaxial) [-]
  double eps_lateral = 0; ///< (W - W0)/W0 [-]
  double eps_vol = 0;     ///< eps_axial + eps_lateral (plane strain) [-]
  double sigma_axial = 0; ///< wall stress, compression negative [Pa]
  double sigma_lateral = 0;
  /// Relative error of the controlled stress against its target, (sigma - target)/target
  /// with both as magnitudes: the lateral stress (biaxial), the vertical (simple shear)
  /// [-].
  double servo_error = 0;
  double sigma_plane = 0; ///< 3D: on the plane-strain walls
  double gamma = 0;       ///< simple shear: shear strain tan(theta) [-]
  double tau = 0;         ///< simple shear: shear stress on the top wall [Pa]
  double pore_ratio = 0;
  double coordination = 0;
  double kinetic_energy = 0;
  double unbalanced_ratio = 0;
};

/// Summary of a finished test.
struct ExperimentSummary
{
  GenerationResult generation{};
  unsigned long long isotropic_steps = 0;
  bool isotropic_converged = false;
  unsigned long long loading_steps = 0;
  /// Wall time of this process's part of the test [s].
  double wall_seconds = 0;
  double time_step = 0;
  std::size_t n_particles = 0;
  /// The peak of the loading stage over every step (not only the recorded
  /// rows): the largest |sigma_axial - sigma_lateral| (biaxial) or |tau|
  /// (simple shear) [Pa], the loading strain magnitude there [-] and the
  /// stress ratio sigma_axial/sigma_lateral or |tau/sigma_vertical| there [-].
  double peak_stress = 0, peak_strain = 0, peak_ratio = 0;
};

/// Stage of a biaxial or simple shear test.
enum class ExperimentPhase : std::int32_t
{
  generation = 0, ///< the sample generation by radius expansion (not resumable)
  isotropic = 1,  ///< isotropic servo loading to the confining stress
  loading = 2     ///< axial (biaxial) or shear loading
};

/**
 * Everything the drivers keep between steps besides the Simulation: with
 * the Simulation's own state (Simulation::save_state) it lets a test resume
 * exactly where it was (run_biaxial_test with @p resume). Trivially copyable,
 * for checkpoints.
 */
struct ExperimentState
{
  ExperimentPhase phase = ExperimentPhase::generation;
  ExperimentSummary summary;
  /// The particles' friction, restored after the isotropic stage [-].
  double friction = 0;
  /// Step count at the start of the current stage.
  unsigned long long stage_start = 0;
  // Loading stage: reference sizes and the next output points.
  double h0 = 0, w_start = 0, solid = 0, v_start = 0;
  double next_row = 0, next_snap = 0;
  unsigned int snap = 1;
  /// Simple shear: the shear strain and the sample's fixed sizes.
  double gamma = 0, width = 0, bottom = 0, area_top = 0;
  /// Periodic shear: the top layer's height over the bottom layer at the
  /// start of shear [m], its vertical displacement since [m], and the
  /// servo's integral speed and gain (contact stiffness and dashpots) [m/s,
  /// N/m, N s/m].
  double layer_gap0 = 0, layer_lift = 0, layer_integral = 0, layer_k = 0, layer_b = 0;
  /// Loading strain reached (axial strain magnitude or gamma) [-].
  double strain = 0;
};

/// Callbacks of a running test.
template <int dim>
struct ExperimentObserver
{
  std::function<void(const TestRow&)> row;
  /// Called with the stage name and a running snapshot number.
  std::function<void(const Simulation<dim>&, const std::string&, unsigned int)> snapshot;
  std::function<void(const std::string&)> progress;
  /**
   * Called after every step of the isotropic and loading stages with the
   * driver's state, at a point where the test can be saved and resumed
   * exactly. It must not change the simulation; it may throw to stop.
   */
  std::function<void(const Simulation<dim>&, const ExperimentState&)> safe_point;
  /// Called every 100 steps or so of the sample generation, which cannot be
  /// resumed; it may throw to stop.
  std::function<void()> poll;
  /// Called with what the user should know about the test (e.g. a sample
  /// generation that stopped at its relaxation limit).
  std::function<void(const std::string&)> warning;
};

/// Progress lines of a stage: strain (or another measure of progress),
/// steps per second and remaining time, at most one per interval.
class ProgressLine
{
public:
  using Clock = std::chrono::steady_clock;
  /// @p quantity names the measure of progress ("strain", or "t" with @p
  /// unit " s" for a simulated time, printed in general format).
  ProgressLine(const std::function<void(const std::string&)>& out, double interval,
               std::string quantity = "strain", std::string unit = "")
      : out(out), interval(interval), quantity(std::move(quantity)),
        unit(std::move(unit)), start(Clock::now()), last(start)
  {
  }
  /// A line for @p stage at step @p steps and progress @p value of @p target
  /// (0: no target), unless the last one is younger than the interval (or
  /// @p force). The rate is over the steps since the last line of the stage
  /// (none before the stage has taken a step), the remaining time is
  /// extrapolated from the stage's progress while it is below the target.
  void report(const std::string& stage, unsigned long long steps, double value,
              double target, const std::string& extra = "", bool force = false);
  /// A new stage starts at step @p steps and progress @p value.
  void new_stage(unsigned long long steps, double value = 0);
  /// Wall time since the start [s].
  double seconds() const;

private:
  std::function<void(const std::string&)> out;
  double interval;
  std::string quantity, unit;
  Clock::time_point start, last, stage_start = Clock::now();
  unsigned long long last_steps = 0;
  double stage_value = 0; ///< the progress at the start of the stage
};

/// What a stage works on.
template <int dim>
struct StageContext
{
  Simulation<dim>& sim;
  const ExperimentParameters& p;
  const ExperimentObserver<dim>& obs;
  /// The driver's state: reference sizes, output points, the phase.
  ExperimentState& st;
  ProgressLine& progress;
};

/**
 * One stage of an experiment: the sample generation, the isotropic stage,
 * the axial or shear loading. A stage adds the fixes it needs (servo,
 * stress boundary, radius expansion), steps the simulation until its end
 * criterion holds, removes its fixes and leaves its results in the
 * context's state; a stage whose phase is the phase of a resumed state
 * continues from that state.
 */
template <int dim>
class Stage
{
public:
  virtual ~Stage() = default;
  virtual std::string name() const = 0;
  virtual ExperimentPhase phase() const = 0;
  virtual void run(StageContext<dim>& c) = 0;
};

/// The stages of the element tests.
template <int dim>
std::unique_ptr<Stage<dim>> generation_stage();
template <int dim>
std::unique_ptr<Stage<dim>> isotropic_stage();
/// Axial loading of the biaxial test, lateral stress by servo walls or by
/// the stress boundary (@p lateral).
template <int dim>
std::unique_ptr<Stage<dim>> axial_loading_stage(LateralBoundary lateral);
/// Shear loading of the simple shear test.
template <int dim>
std::unique_ptr<Stage<dim>> simple_shear_stage();
/// The box of the element tests' samples: width and height (aspect ratio)
/// for the pore ratio of the drawn radii; 3D: the depth in mean diameters.
template <int dim>
Vec<dim> element_test_box(const ExperimentParameters& p);

/// The shortest period the neighbour search accepts for the radii of @p g:
/// twice the reach 2 r_max + skin (skin half the smallest radius), so that
/// a pair has one image within reach [m].
double minimum_period(const GenerationParameters& g);

/**
 * Shear of a periodic layer (ExperimentParameters::periodic_lateral): the
 * particles next to the bottom and top walls become rough layers of fixed
 * particles (the walls are switched off); the bottom layer stays, the top
 * one moves along x at the shear rate times the layer's height and along
 * the axis by the servo of eq. 2.14 on its normal stress. Rows: gamma = U/H,
 * tau and sigma on the top layer, the dilation; snapshots "shear start",
 * "shear" and "final" (for the profiles).
 */
template <int dim>
std::unique_ptr<Stage<dim>> periodic_shear_stage();

/**
 * Run @p stages in order. With @p resume (a state passed to the observer's
 * safe_point, and @p sim restored to the Simulation state of that moment)
 * the stages before the resumed phase are skipped.
 */
template <int dim>
ExperimentSummary run_stages(const std::vector<std::unique_ptr<Stage<dim>>>& stages,
                             Simulation<dim>& sim, const ExperimentParameters& p,
                             const ExperimentObserver<dim>& observer,
                             const ExperimentState* resume = nullptr);

/**
 * Biaxial test: the stages generation, isotropic and axial loading (radius
 * expansion, isotropic servo loading to the confining stress, then axial
 * loading at constant rate with the lateral stress kept by the chosen
 * boundary). With @p resume (a state passed to the observer's
 * safe_point, and @p sim restored to the Simulation state of that moment),
 * the test continues from there without generating a sample.
 */
template <int dim>
ExperimentSummary run_biaxial_test(Simulation<dim>& sim, const ExperimentParameters& p,
                                   const ExperimentObserver<dim>& observer,
                                   const ExperimentState* resume = nullptr);

/**
 * Periodic shear test (like the FE problem of seed §6.4): a sample periodic
 * along the lateral axes generated between the axial walls, compressed to
 * the confining stress by the axial walls alone, then sheared between rough
 * layers (periodic_shear_stage).
 */
template <int dim>
ExperimentSummary run_periodic_shear_test(Simulation<dim>& sim,
                                          const ExperimentParameters& p,
                                          const ExperimentObserver<dim>& observer,
                                          const ExperimentState* resume = nullptr);

/**
 * Simple shear test: sample and isotropic stage as the biaxial test, then
 * the side walls rotate about their lower ends at a constant shear rate
 * while the top wall keeps the vertical stress (servo) and follows the
 * side walls horizontally.
 */
template <int dim>
ExperimentSummary run_simple_shear_test(Simulation<dim>& sim,
                                        const ExperimentParameters& p,
                                        const ExperimentObserver<dim>& observer,
                                        const ExperimentState* resume = nullptr);

/// Outcome of isotropic_compression().
struct IsotropicCompression
{
  double volume_start = 0; ///< at the confining stress [m^3] (2D: per unit thickness)
  double volume_end = 0;   ///< at the final stress [m^3]
  double eps_vol = 0;      ///< volume_end / volume_start - 1 [-]
  bool converged = false;  ///< both stages met the isotropic stage's criteria
  unsigned long long steps = 0;
  /// At the last check: the largest relative error of a servo wall's stress
  /// and the unbalanced force ratio [-].
  double stress_error = 0, unbalanced_ratio = 0;
};

/**
 * Isotropic compression of a sample in its box of walls at the confining
 * stress (the state at the end of the isotropic stage) to @p final_stress:
 * with LateralBoundary::servo_walls every wall (3D: but the plane-strain
 * pair) is servo-controlled and the volume is the box's; with
 * LateralBoundary::boundary_balls the lateral walls are switched off, the
 * lateral stress is applied by the stress boundary of p.boundary_force, the
 * axial walls are servo-controlled and the volume is boundary_ball_volume().
 * Each boundary first settles at p.confining_stress (the reference volume),
 * then at the final stress, each stage until the isotropic stage's criteria
 * (p.stress_tolerance, the unbalanced force threshold) hold or
 * p.max_isotropic_steps. Same volumetric strain from both boundaries means
 * that the boundary-ball volume measures the sample's compression.
 */
template <int dim>
IsotropicCompression isotropic_compression(Simulation<dim>& sim,
                                           const ExperimentParameters& p,
                                           double final_stress, LateralBoundary lateral);

/**
 * Volume of a sample without lateral walls from its boundary balls: the
 * height [lo, hi] along the axial axis is cut into slabs of about one mean
 * diameter; in each slab the width runs from the leftmost to the rightmost
 * ball surface (x - r, x + r of the balls reaching into it), and the volume is
 * the sum of width times slab height (times the depth between the
 * plane-strain walls in 3D). A block sliding along a band keeps this volume,
 * whereas the outer extent of the sample counts the slip as dilation.
 */
template <int dim>
double boundary_ball_volume(const Simulation<dim>& sim, double lo, double hi);

} // namespace cosserat::dem
