#pragma once
/**
 * @file
 * Postprocessors: what is made from a run's outputs after its last step,
 * modelled on ASPECT's Postprocess::Interface. Each postprocessor registers
 * itself with COSSERAT_REGISTER_POSTPROCESSOR at the end of its own file in
 * postprocess/; the solver runs every registered one on rank 0 after the
 * run, so a new one touches this folder only.
 *
 * Shipped: "response plot" (response.png from response.csv and the
 * problem's figure) and "profile plot" (profile.png from profile.csv).
 */

#include "common/registry.h"
#include "problems/problem.h"

#include <functional>
#include <memory>
#include <string>

namespace cosserat::postprocess
{
/// What a postprocessor sees at the end of a run.
struct RunOutput
{
  const problems::Problem& problem;
  /// The run's output directory (exists, holds the CSV files and fields).
  std::string directory;
  /// Output/Plot: whether figures are wanted.
  bool plots_wanted = true;
};

/// A postprocessor. Const and stateless, like the laws.
class Postprocessor
{
public:
  virtual ~Postprocessor() = default;
  /// Make the outputs; returns a message for the terminal ("" when there is
  /// nothing to say). Never throws for a missing tool: it says so instead.
  virtual std::string execute(const RunOutput& run) const = 0;
  /// Files it wrote into the output directory (for the run's summary).
  virtual std::vector<std::string> files(const RunOutput& run) const = 0;
};

/// One registered postprocessor.
struct PostprocessorEntry
{
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Postprocessor>()> create;
};

/// The registry of the postprocessors (common/registry.h).
Registry<PostprocessorEntry>& postprocessor_registry();
bool register_postprocessor(PostprocessorEntry entry);

/// Run every registered postprocessor; returns their messages, one per line.
std::string run_all(const RunOutput& run);
} // namespace cosserat::postprocess

#define COSSERAT_REGISTER_POSTPROCESSOR(identifier, ...)                                 \
  namespace                                                                              \
  {                                                                                      \
  const bool registered_postprocessor_##identifier =                                     \
      ::cosserat::postprocess::register_postprocessor(__VA_ARGS__);                      \
  }
