#pragma once
/**
 * @file
 * The DEM -> continuum link (seed §3.3.1): from a DEM biaxial curve extract
 * E_i/sigma_c, nu_i, phi (peak) and psi (dilation rate at the peak) as in
 * Table 3.1, calibrate C1..C4 with the calibration of the test the curve
 * comes from (material/calibration.h: plane-strain biaxial for the DEM
 * biaxial tests, which are all plane strain; triaxial eq. 3.43 on request),
 * write a material section for the FE parameter files, print the
 * admissibility report of the constants and compare the DEM curve with the
 * material-point prediction of the same test (Fig. 3.2).
 *
 * Curves are in the continuum convention: compression negative, kPa.
 */

#include <string>
#include <vector>

namespace cosserat::dem
{
/// One point of a biaxial curve.
struct CurvePoint
{
  double eps_axial;     ///< [-], compression negative
  double eps_lateral;   ///< [-]
  double eps_vol;       ///< [-], compression negative
  double sigma_axial;   ///< [kPa], compression negative
  double sigma_lateral; ///< [kPa]
  double pore_ratio = -1;
};

/// Read the columns eps_axial, eps_lateral, eps_vol, sigma_axial_kPa,
/// sigma_lateral_kPa (and pore_ratio if present) of a cosserat-dem biaxial
/// CSV. Throws std::runtime_error naming the file and the problem.
std::vector<CurvePoint> read_biaxial_curve(const std::string& path);

/// Table 3.1 quantities of a curve.
struct ExtractedQuantities
{
  double confining_stress; ///< sigma_c [kPa], negative
  double initial_modulus;  ///< E_i [kPa]
  /// Standard error of E_i from the least-squares fit [kPa].
  double initial_modulus_error = 0;
  /// Axial strain range of the fit (compression positive magnitudes) [-].
  double fit_strain_begin = 0, fit_strain_end = 0;
  /// Deviator at the first point of the fit [kPa] (the fit line passes through it).
  double fit_deviator_begin = 0;
  double stiffness_ratio; ///< E_i/|sigma_c| [-]
  double poisson_ratio; ///< nu_i = -d eps_lateral / d eps_axial at the start, clamped to
                        ///< [0, 0.49] [-]
  double poisson_ratio_unclamped; ///< the same slope before clamping [-]
  double peak_stress_ratio;       ///< R_f = sigma_1/sigma_3 at the peak [-]
  double friction_angle;          ///< phi = asin((R_f - 1)/(R_f + 1)) [deg]
  double dilation_rate;           ///< -d eps_vol / d eps_axial at the peak [-]
  double dilatancy_angle; ///< psi = atan(dilation rate) [deg] (nu_f = (1 + tan psi)/2,
                          ///< eq. 3.37)
  /// Plane-strain dilatancy angle, sin psi = eps_v_rate/|eps1_rate - eps2_rate|
  /// = d/|2 + d| with d the dilation rate [deg].
  double plane_strain_dilatancy_angle;
  double peak_axial_strain; ///< [-]
  double initial_pore_ratio;
  std::size_t n_initial_points;
  std::size_t n_window_points;
};

/**
 * E_i and nu_i: least-squares slopes through the first point over the
 * points whose deviator is below @p initial_fraction of the peak deviator,
 * or, if @p initial_strain_range > 0, over the points with -eps_axial within
 * that range of the first point; E_i with its standard error. phi at the
 * largest stress ratio; the dilation rate: least-squares slope of eps_vol
 * over eps_axial within +-@p window of the peak strain.
 * Throws std::runtime_error when the curve has no usable peak.
 */
ExtractedQuantities extract_quantities(const std::vector<CurvePoint>& curve,
                                       double initial_fraction = 0.3,
                                       double window = 0.005,
                                       double initial_strain_range = 0);

/// Which calibration the link uses.
enum class LinkTest
{
  automatic, ///< from the curve: the cosserat-dem biaxial tests are plane strain
  triaxial,  ///< eq. 3.43, as the seed does
  biaxial    ///< plane-strain biaxial at constant lateral stress
};

/// Options of the link.
struct LinkOptions
{
  LinkTest test = LinkTest::automatic;
  double initial_fraction = 0.3;
  /// > 0: fit E_i and nu_i over -eps_axial in [0, this] instead [-].
  double initial_strain_range = 0;
  double window = 0.005;
  double internal_length = 1.0; ///< [mm]
  double void_ratio = -1;       ///< < 0: the curve's initial pore ratio (or 0.6)
  bool plots = true;
};

/**
 * Run the link on @p curve and write into @p directory: calibration.txt
 * (Tables 3.1 and 3.2 and the admissibility report), calibrated_material.prm
 * (a material section whose 'Constants given as' names the test),
 * material_point_biaxial.csv (plane strain, the DEM's test and stress path),
 * material_point_triaxial.csv (triaxial compression from the same
 * constants) and dem_vs_hypoplastic.png (Fig. 3.2, with gnuplot). Returns a
 * short report. Without the material library only the extraction is done.
 * Warnings (quantity_warnings(), and the admissibility report's warning:
 * the plane-strain path of the constants has no stationary state, or
 * mobilises another friction angle) are added to @p warnings, to
 * calibration.txt and to the head of calibrated_material.prm.
 * Throws std::invalid_argument when the calibration has no admissible
 * solution (the message lists the candidates).
 */
std::string run_calibration_link(const std::vector<CurvePoint>& curve,
                                 const LinkOptions& options, const std::string& directory,
                                 std::vector<std::string>* warnings = nullptr);

/// Warnings about the Table 3.1 quantities of @p q: a dilatancy angle or a
/// friction angle outside the range of granular materials (|psi| > 45 deg,
/// phi outside 10-65 deg), the signature of a curve from too few particles
/// or of a test that did not reach its peak.
std::vector<std::string> quantity_warnings(const ExtractedQuantities& q,
                                           bool plane_strain);

/// Whether the material library (calibration, material point) is linked in.
bool calibration_available();

/// Run gnuplot on @p script in @p directory if gnuplot is installed; returns success.
bool run_gnuplot(const std::string& directory, const std::string& script);
} // namespace cosserat::dem
