#pragma once
/**
 * @file
 * Parameter file of the strain-path driver `cosserat-point run FILE.prm`.
 *
 *   subsection Strain path
 *     set Test type          = triaxial compression
 *     set Confining pressure = 100      # [kPa], positive
 *     set Targets          = -0.2     # end values of the stages
 *     set Maximum increment = 1e-4
 *     set Mixed stages     =          # for Test type = mixed
 *   end
 *   subsection Output
 *     set Directory = results/triaxial_compression
 *   end
 *   subsection Material
 *     ... (material/material_parameters.h)
 *   end
 */

#include "material/material_parameters.h"
#include "point/strain_path_driver.h"

#include <deal.II/base/parameter_handler.h>

#include <string>

namespace cosserat::point
{
/// Everything `cosserat-point run` reads.
struct StrainPathParameters
{
  std::string test_type_name;
  bool mixed = false;
  TestType test_type = TestType::triaxial_compression;
  /// The initial isotropic stress and cell stress sigma_c [kPa], negative:
  /// minus the entry 'Strain path/Confining pressure'.
  double confining_stress = -100.0;
  std::vector<double> targets;
  double max_increment = 1e-4;
  std::string mixed_stages;
  std::string output_directory;
  /// Legal but doubtful input (e.g. a strain target beyond large_strain),
  /// for the program to print.
  std::vector<std::string> warnings;
  /// Axial strain magnitude of a target above which a warning is given
  /// (twice that for the shear strain of simple shear) [-].
  static constexpr double large_strain = 0.5;
  bool plot = true;
  bool overwrite = false;
  material::MaterialSection material;
  /// Folder of the parameter file, for relative paths in the material
  /// section (set before parse_parameters(); empty: the working directory).
  std::string input_directory;

  static void declare_parameters(dealii::ParameterHandler& prm);
  /// Throws InputError naming the entry on bad values.
  void parse_parameters(dealii::ParameterHandler& prm);

  /// The loading programme the parameters describe.
  LoadingProgramme programme() const;
};

/**
 * Parse the mixed-control stages: stages separated by ';', each a list of
 * "name=value" with names from strain_control_names() (strain control) or
 * stress_control_names() (stress control), plus "n=increments". Strain
 * components not named are held. Throws InputError.
 */
std::vector<Stage> parse_mixed_stages(const std::string& text);
} // namespace cosserat::point
