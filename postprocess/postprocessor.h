#pragma once
/**
 * @file
 * Postprocessors, modelled on ASPECT's Postprocess::Interface: each one is
 * executed after every converged step (and once for the initial state),
 * writes its own files into the output directory, keeps what it needs for a
 * restart through save()/load(), and finishes its products (figures,
 * summary lines) when the loading ends. Each registers itself with
 * COSSERAT_REGISTER_POSTPROCESSOR at the end of its own file in
 * postprocess/, with its parameters in `subsection Postprocess/<name>`; the
 * names form the Patterns::MultipleSelection of `Postprocess/List of
 * postprocessors`. A new output is one new file here; neither the solver
 * nor the problems are touched.
 *
 * Shipped: "response table" (response.csv, response.png), "steps table"
 * (steps.csv), "fields" (solution.pvd with pvtu/vtu pieces), "profile"
 * (profile.csv, profile.png, for problems that ask for one) and
 * "localization monitor" (localization.csv, warnings when a band is not
 * resolved by the mesh).
 */

#include "common/registry.h"
#include "postprocess/simulation_view.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/lac/vector.h>

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::postprocess
{
/// What postprocessors report from a step: progress notes for the terminal
/// (rank 0's standard output, shown unless the run is quiet), warnings
/// (standard error and summary.txt), and cell fields of their own for the
/// field output of the same step.
struct Messages
{
  std::vector<std::string> notes;
  std::vector<std::string> warnings;
  /// Name and value per locally owned active cell (by active_cell_index).
  std::vector<std::pair<std::string, dealii::Vector<float>>> cell_fields;
};

/// A postprocessor. Every call is collective: all ranks call it in the same
/// order with the same view; files are written by the ranks that own data.
class Postprocessor
{
public:
  virtual ~Postprocessor() = default;

  /// Read the entries declared by the registration, inside the
  /// postprocessor's own subsection.
  virtual void parse_parameters(dealii::ParameterHandler& prm) { (void)prm; }

  /// A new run starts: write headers; execute() follows for step 0.
  virtual void initialize(const SimulationView& view) { (void)view; }

  /// A run continues from a checkpoint: load() has restored the state of the
  /// checkpoint's step; rewrite what a killed run may have left beyond it.
  virtual void resume(const SimulationView& view) { (void)view; }

  /// After every converged step (view.statistics().step), and for the
  /// initial state (step 0) of a new run.
  virtual void execute(const SimulationView& view, Messages& messages) = 0;

  /// The loading has ended: it finished or stopped (@p interrupted false), or
  /// was interrupted by a signal before a checkpoint. Finish what the last
  /// step needs (e.g. the fields of the last step, figures).
  virtual void finalize(const SimulationView& view, bool interrupted, Messages& messages)
  {
    (void)view;
    (void)interrupted;
    (void)messages;
  }

  /// Lines for the run's summary (rank 0).
  virtual std::vector<std::string> summary() const { return {}; }

  /// Files it wrote into the output directory (for the summary).
  virtual std::vector<std::string> files() const { return {}; }

  /// State for a checkpoint (the same on every rank), and its restoration.
  virtual void save(std::ostream& out) const { (void)out; }
  virtual void load(std::istream& in) { (void)in; }
};

/// One registered postprocessor.
struct PostprocessorEntry
{
  std::string name;
  std::string description;
  /// Declare the postprocessor's entries (inside its own subsection); may be
  /// empty.
  std::function<void(dealii::ParameterHandler&)> declare_parameters;
  std::function<std::unique_ptr<Postprocessor>()> create;
  /// Executed after all others (the field output, which writes the cell
  /// fields the others made).
  bool after_others = false;
};

/// The registry of the postprocessors (common/registry.h).
Registry<PostprocessorEntry>& postprocessor_registry();
bool register_postprocessor(PostprocessorEntry entry);

/// The postprocessors selected in the parameter file, executed in the order
/// of their names (those registered with after_others last).
class PostprocessorSet
{
public:
  /// `subsection Postprocess`: the list and every postprocessor's own
  /// subsection.
  static void declare_parameters(dealii::ParameterHandler& prm);
  /// Create and configure the selected postprocessors.
  void parse_parameters(dealii::ParameterHandler& prm);
  /// Select by name without a parameter file (tests); default parameters.
  void select(const std::vector<std::string>& names);

  void initialize(const SimulationView& view);
  void resume(const SimulationView& view);
  void execute(const SimulationView& view, Messages& messages);
  void finalize(const SimulationView& view, bool interrupted, Messages& messages);
  std::vector<std::string> summary() const;
  std::vector<std::string> files() const;
  /// Every postprocessor's state, tagged with its name; load() refuses a
  /// checkpoint whose list differs.
  void save(std::ostream& out) const;
  void load(std::istream& in);

  /// Names of the selected postprocessors, in execution order.
  std::vector<std::string> names() const;
  bool empty() const { return members.empty(); }

private:
  std::vector<std::pair<std::string, std::unique_ptr<Postprocessor>>> members;
};
} // namespace cosserat::postprocess

#define COSSERAT_REGISTER_POSTPROCESSOR(identifier, ...)                                 \
  namespace                                                                              \
  {                                                                                      \
  const bool registered_postprocessor_##identifier =                                     \
      ::cosserat::postprocess::register_postprocessor(__VA_ARGS__);                      \
  }
