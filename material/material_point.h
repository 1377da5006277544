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

/// State of one material point.
struct State
{
  /// T11, T22, T33, T12, T21 [kPa].
  std::array<double, n_stress> stress{};
  /// M31, M32 [kPa*mm].
  std::array<double, n_couple> couple_stress{};
  /// Void (pore) ratio e [-].
  double void_ratio = 0.6;
  /// Accumulated equivalent deviatoric strain, sum of
  /// sqrt(2/3)*|dev sym(dE)| over the increments [-].
  double accumulated_deviatoric_strain = 0.0;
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

  double dT_dE(unsigned int i, unsigned int j) const { return matrix[i][j]; }
  double dT_dk(unsigned int i, unsigned int j) const { return matrix[i][n_stress + j]; }
  double dm_dE(unsigned int i, unsigned int j) const { return matrix[n_stress + i][j]; }
  double dm_dk(unsigned int i, unsigned int j) const
  {
    return matrix[n_stress + i][n_stress + j];
  }
};

/// Outcome of one integration.
enum class Status
{
  ok,
  failed
};

/// What integrate() reports besides the state.
struct IntegrationResult
{
  Status status = Status::ok;
  /// Static string saying why it failed; empty when ok.
  const char* reason = "";
  /// Factor by which the host should scale the increment and retry
  /// (< 1 on failure; may be > 1 when the step was easy).
  double suggested_step_factor = 1.0;
  /// Number of substeps used.
  unsigned int n_substeps = 0;
  /// Estimated relative local error of the returned stress.
  double error_estimate = 0.0;

  bool ok() const { return status == Status::ok; }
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

  /// Registered name of the law.
  virtual std::string name() const = 0;

  /// Internal (characteristic) length l [mm].
  virtual double internal_length() const = 0;

  /// Bounds (e_min, e_c) of the void ratio the law is defined for: an
  /// initial void ratio must lie above the first and, within a margin,
  /// below the second. (0, infinity) for laws that do not depend on e.
  virtual std::pair<double, double> void_ratio_limits() const
  {
    return {0.0, std::numeric_limits<double>::infinity()};
  }
};

/// Whether every value of @p s (stresses, couple stresses, void ratio,
/// accumulated strain) is finite.
bool is_finite(const State& s);
/// Whether every entry of @p t is finite.
bool is_finite(const Tangent& t);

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
