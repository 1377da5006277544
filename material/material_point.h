#pragma once
/**
 * @file
 * The plane-strain Cosserat material point: states, strain increments,
 * tangents and the abstract law interface.
 *
 * Component order (seed eq. 5.3), used everywhere in the project:
 *   generalized stress  (T11, T22, T33, T12, T21, M31, M32)
 *   generalized strain  (E11, E22, E33, E12, E21, k1,  k2)
 * with E12 = u1,2 + omega, E21 = u2,1 - omega, k_i = omega,i (eq. 5.5).
 * Compression is negative. Stresses in kPa, lengths in mm, couple stresses
 * in kPa*mm, curvatures in 1/mm.
 *
 * The interface follows MGIS: the host owns the state at the start of the
 * increment (never modified) and the state at the end (written); the law
 * objects are immutable and keep no history. integrate() never throws and
 * never aborts; it reports failure through a status and a suggested step
 * factor, like a UMAT's PNEWDT.
 */

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cosserat::material
{
/// Number of stress components (T11, T22, T33, T12, T21).
inline constexpr unsigned int n_stress = 5;
/// Number of couple-stress components (M31, M32).
inline constexpr unsigned int n_couple = 2;
/// Number of generalized stress / strain components.
inline constexpr unsigned int n_generalized = n_stress + n_couple;

/// Indices into the generalized vectors.
enum Component : unsigned int
{
  c11 = 0,
  c22 = 1,
  c33 = 2,
  c12 = 3,
  c21 = 4,
  c31 = 5, ///< M31 or k1 = omega,1
  c32 = 6  ///< M32 or k2 = omega,2
};

/// Names of the generalized stress components, in the order above:
/// T11, T22, T33, T12, T21, M31, M32. The one place the order is spelled.
const std::array<const char*, n_generalized>& stress_component_names();
/// Names of the generalized strain components: E11, E22, E33, E12, E21, k1, k2.
const std::array<const char*, n_generalized>& strain_component_names();

/// A law-specific internal variable, as the law declares it
/// (MaterialLaw::internal_variables()). Hosts store, checkpoint, write and
/// plot the values under these names without knowing the law.
struct InternalVariable
{
  std::string name;        ///< e.g. "plastic_strain"; snake_case, no spaces
  std::string unit;        ///< e.g. "-" or "kPa"
  std::string description; ///< one line
  double initial_value = 0.0;
};

/// State of one material point.
struct State
{
  /// T11, T22, T33, T12, T21 [kPa].
  std::array<double, n_stress> stress{};
  /// M31, M32 [kPa*mm].
  std::array<double, n_couple> couple_stress{};
  /// Void (pore) ratio e [-], updated by every law by eq. 4.32.
  double void_ratio = 0.6;
  /// Accumulated equivalent deviatoric strain, sum of
  /// sqrt(2/3)*|dev sym(dE)| over the increments [-], updated by every law.
  double accumulated_deviatoric_strain = 0.0;
  /// The law's own internal variables, in the order of
  /// MaterialLaw::internal_variables(), as many as it declares (an Abaqus
  /// UMAT's NSTATV may be in the hundreds); MaterialLaw::initialize_state()
  /// sizes it. Empty for laws without any, so copying a state allocates
  /// nothing for them.
  std::vector<double> internal;

  /// Generalized stress (T11, T22, T33, T12, T21, M31, M32).
  std::array<double, n_generalized> generalized() const
  {
    return {{stress[0], stress[1], stress[2], stress[3], stress[4], couple_stress[0],
             couple_stress[1]}};
  }
  /// Set stress and couple stress from a generalized vector.
  void set_generalized(const std::array<double, n_generalized>& g)
  {
    for (unsigned int i = 0; i < n_stress; ++i)
      stress[i] = g[i];
    for (unsigned int i = 0; i < n_couple; ++i)
      couple_stress[i] = g[n_stress + i];
  }
};

/// Append @p s to @p out: the generalized stress, the void ratio, the
/// accumulated deviatoric strain, the number of internal values and the
/// values (for checkpoints).
void serialize(const State& s, std::vector<double>& out);
/// Read a state written by serialize() from @p in at position @p k, which
/// is advanced; false (and @p k unchanged) if @p in ends too early or the
/// count is not a whole number.
bool deserialize(const std::vector<double>& in, std::size_t& k, State& s);

/**
 * Where and when a host integrates a material point, for laws that need it
 * (an Abaqus UMAT's NOEL, NPT, COORDS, CELENT, TIME, DTIME, JSTEP(1),
 * KINC); the project's own laws ignore it. The pseudo time is the load
 * factor in `cosserat` and the number of increments in `cosserat-point`.
 */
struct PointContext
{
  unsigned int element = 1;            ///< 1-based number of the element (cell)
  unsigned int point = 1;              ///< 1-based number of the point in it
  std::array<double, 3> coordinates{}; ///< of the point [mm]
  double characteristic_length = 1.0;  ///< of the element [mm]
  double time = 0.0;                   ///< pseudo time at the start of the increment
  double time_increment = 1.0;         ///< pseudo-time increment
  unsigned int step = 1;               ///< 1-based loading step (Abaqus' KSTEP)
  unsigned int increment = 1;          ///< 1-based increment number (KINC)
};

/// Increment of the generalized strain over one step (seed eq. 5.5).
struct StrainIncrement
{
  /// dE11, dE22, dE33, dE12, dE21 [-]; dE33 = 0 in plane strain.
  std::array<double, n_stress> strain{};
  /// dk1 = d(omega,1), dk2 = d(omega,2) [1/mm].
  std::array<double, n_couple> curvature{};

  double operator[](unsigned int i) const
  {
    return i < n_stress ? strain[i] : curvature[i - n_stress];
  }
  double& operator[](unsigned int i)
  {
    return i < n_stress ? strain[i] : curvature[i - n_stress];
  }
};

/**
 * Consistent tangent d(generalized stress at the end)/d(strain increment),
 * a 7x7 matrix in the component order above. Its four blocks are
 * dT/dE (5x5), dT/dk (5x2), dm/dE (2x5) and dm/dk (2x2) (seed Table 5.1).
 */
struct Tangent
{
  std::array<std::array<double, n_generalized>, n_generalized> matrix{};

  double& operator()(unsigned int i, unsigned int j) { return matrix[i][j]; }
  double operator()(unsigned int i, unsigned int j) const { return matrix[i][j]; }
};

/// Outcome of one integration (MGIS's three values).
enum class Status
{
  success,    ///< the end state meets the law's accuracy control
  unreliable, ///< an end state is returned, but its accuracy was not checked
  failure     ///< no end state: the host must cut the increment
};

/// What integrate() reports besides the state.
struct IntegrationResult
{
  Status status = Status::success;
  /// Static string saying why the result is unreliable or failed; empty on
  /// success.
  const char* message = "";
  /// Factor by which the host should scale the next increment (< 1 on
  /// failure, retrying the increment; may be > 1 when the step was easy),
  /// like a UMAT's PNEWDT.
  double step_factor = 1.0;
  /// Number of substeps used.
  unsigned int n_substeps = 0;
  /// Estimated relative local error of the returned stress.
  double error_estimate = 0.0;

  /// Whether an end state was returned (success or unreliable).
  bool ok() const { return status != Status::failure; }
};

/**
 * Abstract plane-strain Cosserat law. Implementations are immutable after
 * construction, so one object may be shared by all quadrature points and
 * threads.
 */
class MaterialLaw
{
public:
  virtual ~MaterialLaw() = default;

  /**
   * Integrate the law over one increment.
   *
   * @param start    state at the start of the increment (read only)
   * @param increment generalized strain increment
   * @param end      state at the end; on failure it is set to @p start
   * @param tangent  if not null, receives d(end stress)/d(increment); on
   *                 failure a finite fallback tangent is returned
   *
   * Never throws.
   */
  virtual IntegrationResult integrate(const State& start,
                                      const StrainIncrement& increment, State& end,
                                      Tangent* tangent) const noexcept = 0;

  /**
   * integrate() with a substep count kept fixed within a load step, so that
   * the discrete update is a smooth function of the increment across the
   * host's Newton iterations (a count that changes between iterations makes
   * the update jump by about the local tolerance).
   *
   * @param substeps 0: choose the count freely, as integrate() does; > 0: use
   *                 this count while the increment stays within the accuracy
   *                 it was chosen for, and choose a larger one otherwise.
   *                 result.n_substeps reports the count used, which the host
   *                 passes back in its next iteration.
   *
   * Laws without substepping ignore @p substeps. Never throws.
   */
  virtual IntegrationResult integrate_with_substeps(const State& start,
                                                    const StrainIncrement& increment,
                                                    State& end, Tangent* tangent,
                                                    unsigned int substeps) const noexcept
  {
    (void)substeps;
    return integrate(start, increment, end, tangent);
  }

  /**
   * integrate_with_substeps() at a known place and time (@p where). Hosts
   * that know the element, the point and the time call this; laws that need
   * them (the Abaqus UMAT host) override it. Never throws.
   */
  virtual IntegrationResult integrate_at(const PointContext& where, const State& start,
                                         const StrainIncrement& increment, State& end,
                                         Tangent* tangent,
                                         unsigned int substeps) const noexcept
  {
    (void)where;
    return integrate_with_substeps(start, increment, end, tangent, substeps);
  }

  /// Registered name of the law.
  virtual std::string name() const = 0;

  /// Internal (characteristic) length l [mm].
  virtual double internal_length() const = 0;

  /// The law's own internal variables, stored in State::internal in this
  /// order; none by default.
  virtual std::vector<InternalVariable> internal_variables() const { return {}; }

  /**
   * Complete a host's initial state: State::internal gets the declared
   * variables at their initial values. A law may derive more from the rest
   * of the state (the UMAT host puts the void ratio into its STATEV slot).
   * Hosts call it once per point, after setting the stress and the void
   * ratio, and never during a run.
   */
  virtual void initialize_state(State& s) const;

  /// Bounds (e_min, e_c) of the void ratio the law is defined for: an
  /// initial void ratio must lie above the first and, within a margin,
  /// below the second. (0, infinity) for laws that do not depend on e.
  virtual std::pair<double, double> void_ratio_limits() const
  {
    return {0.0, std::numeric_limits<double>::infinity()};
  }
};

/**
 * The status of many material points (a cell, a mesh): the worst of their
 * statuses, the smallest step factor a failing point asked for with its
 * message, and how many returned an unreliable state. The one status type
 * from the material point through the assembly to the Newton log.
 */
struct StatusSummary
{
  Status status = Status::success;
  /// Smallest step factor asked for by a failing point (1 if none failed).
  double step_factor = 1.0;
  /// Message of the reported point: the failing point with the smallest
  /// factor (the lowest element among equal factors), or else the first
  /// unreliable point; empty when all succeeded.
  std::string message;
  /// Points that returned an unreliable state.
  unsigned int n_unreliable = 0;
  /// Where the reported point is: 1-based global number of its element
  /// (the same on any number of ranks), 1-based point number (0: the
  /// element as a whole) and its coordinates [mm].
  unsigned int element = 0, point = 0;
  std::array<double, 2> x{};

  /// Add the outcome of one point integrated at @p where.
  void add(const IntegrationResult& result, const PointContext& where);
  /// Add a failure of a whole element (e.g. a user element), asking for
  /// @p factor, at @p centre.
  void add_failure(double factor, const std::string& why, unsigned int element_number,
                   const std::array<double, 2>& centre);
  /// Merge the summary of other points.
  void merge(const StatusSummary& other);
  /// Whether every point returned a state.
  bool ok() const { return status != Status::failure; }
  /// "element E, point P at (x, y): message" (empty when all succeeded).
  std::string describe() const;
};

/// Whether every value of @p s (stresses, couple stresses, void ratio,
/// accumulated strain) is finite.
bool is_finite(const State& s);
/// Whether every entry of @p t is finite.
bool is_finite(const Tangent& t);

/// Controls of the local integration of laws that substep.
struct IntegrationControls
{
  /// Relative local error accepted for the returned stress [-].
  double tolerance = 1e-4;
  /// Largest number of substeps before the increment is refused.
  unsigned int max_substeps = 512;
  /// Mean pressure -tr(T)/3 below which the rate is not evaluated [kPa].
  double minimum_pressure = 1e-3;
};

/// Void ratio after a strain increment, eq. 4.32 integrated exactly:
/// 1 + e1 = (1 + e0) exp(tr dE).
double updated_void_ratio(double e0, const StrainIncrement& increment);

/// sqrt(2/3)*|dev sym(dE)| of the in-plane + out-of-plane strain increment.
double equivalent_deviatoric_strain(const StrainIncrement& increment);

/// Derivative of equivalent_deviatoric_strain() with respect to the seven
/// generalized strain components (zero at a zero deviatoric increment).
std::array<double, n_generalized>
equivalent_deviatoric_strain_gradient(const StrainIncrement& increment);

} // namespace cosserat::material
