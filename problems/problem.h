#pragma once
/**
 * @file
 * A boundary-value problem: geometry, materials, boundary conditions and
 * loading programme. A new test (periodic shear, simple shear, ...) is one
 * new class registered with COSSERAT_REGISTER_PROBLEM; the solver is not
 * touched.
 *
 * Loading is parametrised by the load factor lambda in [0, 1]; the solver
 * steps lambda with automatic step control.
 */

#include "common/plot.h"
#include "common/registry.h"
#include "element/field_components.h"
#include "material/material_point.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/distributed/tria.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::problems
{
// the components (u1, u2, omega) of the FE system, defined with it
using element::FieldComponent;
using element::omega;
using element::u1;
using element::u2;

/// A prescribed value of one component, on a boundary or at one vertex.
/// The value may vary with position and load (total value, not increment).
struct DirichletCondition
{
  bool at_vertex = false;
  dealii::types::boundary_id boundary_id = 0; ///< used when !at_vertex
  dealii::Point<2> vertex;                    ///< used when at_vertex
  unsigned int component = u1;
  std::function<double(const dealii::Point<2>&, double lambda)> value;
};

/// All DoFs of one component on a boundary move together (one master DoF):
/// with a pressure on the same boundary, a rigid plate under a constant
/// normal force.
struct TieCondition
{
  dealii::types::boundary_id boundary_id = 0;
  unsigned int component = u2;
};

/// Periodicity between two opposite boundaries (direction 0: x, 1: y):
/// u_c(second) = u_c(first) + offset(lambda, c), e.g. a macroscopic shear.
struct PeriodicCondition
{
  dealii::types::boundary_id first = 0, second = 1;
  unsigned int direction = 0;
  std::function<double(double lambda, unsigned int component)> offset;
};

/// A normal pressure (positive = compression) on a boundary [kPa].
struct PressureCondition
{
  dealii::types::boundary_id boundary_id = 0;
  std::function<double(double lambda)> pressure;
};

/// What the solver measures after each converged step.
struct ResponseData
{
  double lambda = 0;
  unsigned int step = 0;
  /// Sum of the internal nodal forces (reactions) per boundary and
  /// component [kPa*mm = N/m per unit thickness; kPa*mm^2 for omega].
  std::map<std::pair<dealii::types::boundary_id, unsigned int>, double> reactions;
  /// Mean of the nodal values per boundary and component (owned DoFs of all
  /// ranks) [mm for u1, u2; rad for omega].
  std::map<std::pair<dealii::types::boundary_id, unsigned int>, double> mean_values;
  double area = 0;         ///< current area [mm^2]
  double initial_area = 0; ///< [mm^2]
};

/// A named scalar measure of the global response.
struct Measure
{
  std::string name;        ///< column name, snake_case, e.g. "sigma_1"
  std::string unit;        ///< e.g. "kPa", "-"
  std::string description; ///< one line
};

/// Nodal values along one boundary, written at every field output as
/// profile_NNNNN.csv and at the end as profile.csv (columns: the coordinate,
/// u1, u2, omega; vertices only, ordered by the coordinate).
struct ProfileRequest
{
  bool enabled = false;
  dealii::types::boundary_id boundary = 0;
  unsigned int coordinate = 1; ///< 0: ordered by x, 1: by y
};

/// Abstract problem.
class Problem
{
public:
  virtual ~Problem() = default;

  /// Declare the problem's own entries (in its own subsection).
  virtual void declare_parameters(dealii::ParameterHandler& prm) const = 0;
  /// Parse them; throw InputError naming the entry on bad values.
  virtual void parse_parameters(dealii::ParameterHandler& prm) = 0;

  /// Coarse mesh with boundary ids; the solver then adds the periodicity and
  /// refines it n_global_refinements() times.
  virtual void
  make_coarse_grid(dealii::parallel::distributed::Triangulation<2>& tria) const = 0;
  virtual unsigned int n_global_refinements() const { return 0; }
  /// Number of cells the mesh will have, known without building it, for the
  /// memory estimate made before any allocation (0: unknown).
  virtual double estimated_cells() const { return 0; }
  /// The parameter entry that sets the cell count, e.g. "Biaxial test/Mesh size".
  virtual std::string mesh_size_entry() const { return ""; }
  /// Material id (index into material_sections()) of the cell with this centre.
  virtual unsigned int material_id(const dealii::Point<2>& cell_center) const
  {
    (void)cell_center;
    return 0;
  }
  /// Names of the parameter-file material sections, by material id.
  virtual std::vector<std::string> material_sections() const = 0;
  /// Stress state at the start, before any load (eq. 5.14 needs one).
  virtual material::State initial_state(const dealii::Point<2>& x,
                                        unsigned int material_id) const = 0;

  virtual std::vector<DirichletCondition> dirichlet_conditions() const = 0;
  virtual std::vector<PressureCondition> pressure_conditions() const = 0;
  virtual std::vector<TieCondition> tie_conditions() const { return {}; }
  virtual std::vector<PeriodicCondition> periodic_conditions() const { return {}; }
  /// A profile of nodal values along a boundary (none by default).
  virtual ProfileRequest profile() const { return {}; }
  /// Figure of the profile CSV (empty: no plot).
  virtual plot::Figure profile_figure() const { return {}; }

  /// The named measures of the global response (e.g. sigma_1,
  /// shear_stress), in the order of measure(); the response table writes
  /// them after the step number.
  virtual std::vector<Measure> measures() const = 0;
  /// Their values for the committed state described by @p data.
  virtual std::vector<double> measure(const ResponseData& data) const = 0;
  /// Short text for the progress line, e.g. "eps1 = -0.0123".
  virtual std::string progress_text(double lambda) const = 0;
  /// Figure of response.csv: column 1 is the step, columns 2, 3, ... the
  /// measures (gnuplot's 1-based columns).
  virtual plot::Figure response_figure() const = 0;
};

/// Registered problems.
struct ProblemEntry
{
  std::string name;
  std::string description;
  std::string subsection;
  std::function<std::unique_ptr<Problem>()> create;
};
/// The registry of the problems (common/registry.h).
Registry<ProblemEntry>& problem_registry();
/// All registered problems, sorted by name.
const std::vector<ProblemEntry>& registered_problems();
bool register_problem(ProblemEntry entry);
std::string problem_selection();
} // namespace cosserat::problems

#define COSSERAT_REGISTER_PROBLEM(identifier, ...)                                       \
  namespace                                                                              \
  {                                                                                      \
  const bool registered_problem_##identifier =                                           \
      ::cosserat::problems::register_problem(__VA_ARGS__);                               \
  }
