#pragma once
/**
 * @file
 * Parameter-file interface of the materials: declaration, parsing with
 * validation, and writing a material section back.
 *
 * A material section (any subsection name, e.g. "Material") looks like
 *
 *   subsection Material
 *     set Law             = micropolar hypoplastic
 *     set Internal length = 1.0        # [mm]
 *     subsection Micropolar hypoplastic
 *       set Constants given as    = triaxial quantities   # or: biaxial quantities, C1 to
 * C4 set Stiffness ratio       = 200   # E_i/|sigma_c| [-] set Friction angle        = 35
 * # [deg] set Dilatancy angle       = 10    # [deg] set Initial Poisson ratio = 0.2   #
 * [-] set C1 = -55.56 ...               # used with "C1 to C4" end end
 */

#include "material/admissibility.h"
#include "material/calibration.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace cosserat::material
{
/// Text of a material section for the law "micropolar hypoplastic" with
/// the constants given as C1..C4 (and the triaxial quantities they came
/// from as comments), ready to paste into a parameter file.
std::string hypoplastic_material_section(const std::string& section_name,
                                         const HypoplasticConstants& constants,
                                         const TriaxialQuantities& origin,
                                         double internal_length);

/// Text of a material section for the law "micropolar hypoplastic" with the
/// constants given as the four quantities of @p test ("triaxial quantities"
/// or "biaxial quantities"), so that the program calibrates them itself and
/// the section says which test they come from; C1..C4 follow as comments.
/// The four fields of @p quantities have the meaning of that test.
std::string hypoplastic_material_section(const std::string& section_name,
                                         const HypoplasticConstants& constants,
                                         CalibrationTest test,
                                         const TriaxialQuantities& quantities,
                                         double internal_length);
} // namespace cosserat::material

#include "material/law_registry.h"
#include "material/material_point.h"

#include <deal.II/base/parameter_handler.h>

#include <memory>

namespace cosserat::material
{
/// What a material section defines besides the law itself.
struct MaterialSection
{
  std::string law_name;
  double internal_length = 1.0;    ///< [mm]
  double initial_void_ratio = 0.6; ///< [-]
  std::shared_ptr<const MaterialLaw> law;
  /// The law's line for the start-up report (its registration's summary
  /// hook), e.g. the admissibility of C1..C4; empty if it has none.
  LawSummary summary;
  /// Legal but doubtful input (psi > phi, e0 above e_c), for the programs to print.
  std::vector<std::string> warnings;
};

/// Declare the entries of a material section; call inside the section.
void declare_material_section(dealii::ParameterHandler& prm);

/// Parse a material section (call inside it) and build its law. Throws
/// InputError naming "@p section_path/Entry" on bad values. Relative paths
/// in a law's entries are taken from @p input_directory (the parameter
/// file's folder; empty: the working directory).
MaterialSection parse_material_section(dealii::ParameterHandler& prm,
                                       const std::string& section_path,
                                       const std::string& input_directory = "");
} // namespace cosserat::material
