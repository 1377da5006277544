#pragma once
/**
 * @file
 * The Abaqus UMAT host: a material law (`abaqus umat`) that calls a UMAT
 * from a shared library for the non-polar part of the generalized stress
 * and completes it with the micropolar terms of a stated elastic rule
 * (docs/theory.md, "The Abaqus UMAT host"; docs/abaqus.md maps every
 * argument).
 *
 * Per increment the UMAT receives the symmetric part of the strain increment
 * in Abaqus' order with engineering shears (plane strain NDI = 3, NSHR = 1:
 * 11, 22, 33, 12; or NTENS = 6 with zero 13, 23 as MOOSE passes them), the
 * symmetric stress at the start in its own stress unit, its STATEV, the
 * total strain, the energies and the point's context (NOEL, NPT, COORDS,
 * CELENT, TIME, DTIME, JSTEP, KINC). The host then forms
 *
 *   T11, T22, T33 = STRESS(1..3),   T12 = STRESS(4) + s,   T21 = STRESS(4) - s,
 *   s  = s0 + mu_c (dE12 - dE21),   m = m0 + l^2 (G + mu_c) dk,   mu_c = r G,
 *
 * with G either given or DDSDDE(4,4) of the previous increment (the first
 * from a call with a zero strain increment when the state is initialised),
 * and the tangent from DDSDDE (column-major) and these terms. PNEWDT < 1 is
 * a failure with that step factor; any non-finite output is a failure with
 * the factor 0.25. The host never lets a non-finite value out.
 */

#include "abaqus/abi.h"
#include "material/material_point.h"

#include <string>
#include <vector>

namespace cosserat::abaqus
{
/// Where the shear modulus G of the micropolar terms comes from.
enum class ShearModulusSource
{
  ddsdde, ///< DDSDDE(4,4) of the previous increment
  given   ///< UmatSettings::shear_modulus
};

/// Everything the host needs besides the law-independent parameters.
struct UmatSettings
{
  std::string library;                    ///< path of the shared library
  std::string symbol = "umat_";           ///< the subroutine's symbol
  std::string material_name = "COSSERAT"; ///< CMNAME, at most 80 characters
  int ntens = 4;                          ///< 4 (plane strain) or 6
  std::vector<double> props;              ///< PROPS, in the UMAT's units
  std::vector<double> initial_statev;     ///< NSTATV initial values
  std::vector<std::string> statev_names;  ///< NSTATV names (snake_case)
  /// 1-based STATEV slot holding the void ratio (initialised from the
  /// host's void ratio, and the host's void ratio afterwards); 0: none, the
  /// host updates e by eq. 4.32.
  int void_ratio_statev = 0;
  /// UMAT stress = stress_scale * stress in kPa (0.001 for MPa, 1000 for Pa).
  double stress_scale = 1.0;
  ShearModulusSource shear_modulus_source = ShearModulusSource::ddsdde;
  double shear_modulus = 0.0;   ///< G [kPa] with ShearModulusSource::given
  double cosserat_ratio = 0.5;  ///< r = mu_c / G [-]
  double internal_length = 1.0; ///< l [mm]
};

/**
 * Load @p symbol from the shared library at @p path. A library stays loaded
 * for the life of the process (a Fortran runtime does not unload cleanly);
 * loading it twice returns the same handle. Throws std::runtime_error with
 * the loader's message.
 */
void* load_symbol(const std::string& path, const std::string& symbol);

/// The UMAT host law; immutable after construction.
class UmatLaw : public material::MaterialLaw
{
public:
  /// Loads the library (load_symbol()); throws std::runtime_error.
  explicit UmatLaw(const UmatSettings& settings);

  /// integrate_at() at element 1, point 1, time 0, increment 1.
  material::IntegrationResult
  integrate(const material::State& start, const material::StrainIncrement& increment,
            material::State& end, material::Tangent* tangent) const noexcept override;

  material::IntegrationResult
  integrate_at(const material::PointContext& where, const material::State& start,
               const material::StrainIncrement& increment, material::State& end,
               material::Tangent* tangent, unsigned int substeps) const noexcept override;

  std::string name() const override { return "abaqus umat"; }
  double internal_length() const override { return s.internal_length; }

  /// STATEV(1..NSTATV) under their names, then the host's own: the total
  /// symmetric strain (umat_strain_11, _22, _33, _12 engineering), SSE, SPD,
  /// SCD (umat_sse, umat_spd, umat_scd, in kPa), the shear modulus G of the
  /// micropolar terms (umat_shear_modulus) and, with NTENS = 6, the stresses
  /// 13 and 23 the UMAT returned (umat_stress_13, umat_stress_23).
  std::vector<material::InternalVariable> internal_variables() const override;

  /// The initial STATEV, zero strain and energies, the void-ratio slot from
  /// s.void_ratio, and G from a call with a zero strain increment.
  void initialize_state(material::State& s) const override;

  const UmatSettings& settings() const { return s; }

private:
  /// One call of the UMAT; returns false if any output is not finite.
  struct Call;
  bool call(Call& c) const noexcept;
  void fallback_tangent(const material::State& start, material::Tangent& K) const;

  UmatSettings s;
  UmatFunction* umat = nullptr;
  char cmname[cmname_length];
  unsigned int n_statev = 0;
  // positions of the host's own variables in State::internal
  unsigned int i_strain = 0, i_energy = 0, i_shear = 0, i_stress_out = 0, n_internal = 0;
};
} // namespace cosserat::abaqus
