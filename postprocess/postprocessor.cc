#include "postprocess/postprocessor.h"

namespace cosserat::postprocess
{
Registry<PostprocessorEntry>& postprocessor_registry()
{
  static Registry<PostprocessorEntry> entries;
  return entries;
}

bool register_postprocessor(PostprocessorEntry entry)
{
  return postprocessor_registry().add(std::move(entry));
}

std::string run_all(const RunOutput& run)
{
  std::string messages;
  for (const auto& e : postprocessor_registry().entries())
  {
    const std::string m = e.create()->execute(run);
    if (!m.empty())
      messages += "cosserat: " + e.name + ": " + m + "\n";
  }
  return messages;
}
} // namespace cosserat::postprocess
