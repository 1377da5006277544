#pragma once
/**
 * @file
 * The `cosserat` program: command line, parameter file, validation, run.
 */

#include "postprocess/postprocessor.h"
#include "solver/adaptive_refinement.h"
#include "solver/cosserat_solver.h"

#include <deal.II/base/parameter_handler.h>

#include <memory>
#include <string>
#include <vector>

namespace cosserat::apps
{
/// Declare every entry of a `cosserat` parameter file.
void declare_application_parameters(dealii::ParameterHandler& prm);

/// A parsed and validated input: settings and the problem.
struct Application
{
  solver::SolverSettings settings;
  std::unique_ptr<problems::Problem> problem;
  /// subsection Adaptive refinement.
  solver::AdaptiveRefinementParameters refinement;
  /// The postprocessors selected in `subsection Postprocess`.
  std::shared_ptr<postprocess::PostprocessorSet> postprocessors;
  /// One line per material section: what its constants do along triaxial
  /// and plane-strain paths (material/admissibility.h), and whether to warn.
  std::vector<std::pair<std::string, bool>> material_summaries;
  /// Legal but doubtful input, printed as warnings.
  std::vector<std::string> warnings;
};

/// Parse @p file with @p overrides; throws InputError naming the entry and
/// the file on bad input. Nothing is written.
Application read_application(dealii::ParameterHandler& prm, const std::string& file,
                             const std::vector<std::string>& overrides);

/// main() of `cosserat`: returns the exit status. @p running becomes true
/// when the run starts writing its results (before it, a failure is bad
/// input, exit 2; after it, exit 3).
/// @p program is how the program was called (argv[0]), for the restart
/// command printed after an interrupt.
int run_application(MPI_Comm comm, const std::vector<std::string>& args, bool& running,
                    const std::string& program = "cosserat");
} // namespace cosserat::apps
