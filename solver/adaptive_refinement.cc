#include "solver/adaptive_refinement.h"

#include "common/input_error.h"
#include "postprocess/field_queries.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/patterns.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

namespace cosserat::solver
{
using namespace dealii;

void AdaptiveRefinementParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Adaptive refinement");
  prm.declare_entry("Enabled", "false", Patterns::Bool(),
                    "Refine the mesh during the loading where the deformation "
                    "localizes (never coarsened).");
  prm.declare_entry(
      "Indicator", "strain increment",
      Patterns::Selection("strain increment|accumulated strain|rotation gradient"),
      "strain increment: the cell average of the equivalent deviatoric strain "
      "increment sqrt(2/3)|dev sym dE| of the last step (where the material "
      "deforms now); accumulated strain: the accumulated one (where it has "
      "deformed); rotation gradient: |grad omega| [rad/mm].");
  prm.declare_entry("Refine fraction", "0.25", Patterns::Double(0, 1),
                    "Mark the cells whose indicator is at least this fraction of its "
                    "largest value [-], in (0, 1].");
  prm.declare_entry(
      "Marked area fraction", "0.05", Patterns::Double(0, 1),
      "Of the cells above Refine fraction, mark only those with the largest "
      "indicator that together cover at most this fraction of the area, before "
      "the Margin is added [-], in (0, 1]. A diffuse field (before the peak) "
      "then marks its few strongest cells instead of most of the specimen.");
  prm.declare_entry(
      "Localization ratio", "4", Patterns::Double(1),
      "Refine only once the largest indicator is at least this many times its mean "
      "over the mesh (the deformation has localized) [-], >= 1.");
  prm.declare_entry("Minimum cell size", "l/4", Patterns::Anything(),
                    "Smallest cell edge: a length [mm], or a multiple of the smallest "
                    "internal length of the materials, e.g. 'l/4' or '0.2 l'.");
  prm.declare_entry("Maximum levels", "3", Patterns::Integer(0, 10),
                    "Refinement levels at most below the base mesh [-].");
  prm.declare_entry("Every", "1", Patterns::Integer(1),
                    "Consider refining after every this many converged steps [-].");
  prm.declare_entry("Margin", "2 l", Patterns::Anything(),
                    "Cells within this distance of a marked cell are refined too, so "
                    "that the band does not leave its fine region: a length [mm] or a "
                    "multiple of the smallest internal length, e.g. '2 l'.");
  prm.declare_entry("Start", "0", Patterns::Double(0, 1),
                    "Load factor from which on the mesh may be refined [-], in [0, 1].");
  prm.leave_subsection();
}

void AdaptiveRefinementParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Adaptive refinement");
  enabled = prm.get_bool("Enabled");
  indicator = prm.get("Indicator");
  refine_fraction = prm.get_double("Refine fraction");
  marked_area_fraction = prm.get_double("Marked area fraction");
  localization_ratio = prm.get_double("Localization ratio");
  minimum_cell_size = prm.get("Minimum cell size");
  maximum_levels = prm.get_integer("Maximum levels");
  every = prm.get_integer("Every");
  margin = prm.get("Margin");
  start = prm.get_double("Start");
  prm.leave_subsection();
  if (!(refine_fraction > 0))
    throw_bad_entry("Adaptive refinement/Refine fraction",
                    std::to_string(refine_fraction), "in (0, 1]");
  if (!(marked_area_fraction > 0))
    throw_bad_entry("Adaptive refinement/Marked area fraction",
                    std::to_string(marked_area_fraction), "in (0, 1]");
  // the forms are checked here, the values once l is known
  length_entry("Adaptive refinement/Minimum cell size", minimum_cell_size, 1.0);
  length_entry("Adaptive refinement/Margin", margin, 1.0);
}

double length_entry(const std::string& entry, const std::string& text, double l)
{
  std::string s;
  for (const char c : text)
    if (c != ' ')
      s += c;
  const std::string allowed =
      "a length in mm (e.g. 0.125) or a multiple of the internal length (e.g. l/4, "
      "0.25 l, 2 l), > 0";
  try
  {
    std::size_t used = 0;
    double value = 0;
    if (!s.empty() && s[0] == 'l')
    {
      if (s == "l")
        value = l;
      else if (s.size() > 2 && s[1] == '/')
      {
        const double d = std::stod(s.substr(2), &used);
        if (used != s.size() - 2)
          throw std::invalid_argument(s);
        value = l / d;
      }
      else
        throw std::invalid_argument(s);
    }
    else
    {
      value = std::stod(s, &used);
      if (used == s.size() - 1 && s.back() == 'l')
        value *= l;
      else if (used != s.size())
        throw std::invalid_argument(s);
    }
    if (!(value > 0) || !std::isfinite(value))
      throw std::invalid_argument(s);
    return value;
  }
  catch (const std::exception&)
  {
    throw_bad_entry(entry, text, allowed);
  }
}

AdaptiveRefinement::AdaptiveRefinement(const AdaptiveRefinementParameters& parameters)
    : p(parameters)
{
}

void AdaptiveRefinement::after_step(LoadingProgramme& programme)
{
  CosseratSolver& fe = programme.solver();
  const unsigned int step = programme.step();
  if (!p.enabled || step % p.every != 0 || fe.committed_lambda() < p.start)
    return;
  const MPI_Comm comm = fe.mpi_communicator();
  double l = 1e300;
  for (unsigned int m = 0; m < fe.n_materials(); ++m)
    l = std::min(l, fe.law(m).internal_length());
  const double h_min =
      length_entry("Adaptive refinement/Minimum cell size", p.minimum_cell_size, l);
  const double margin = length_entry("Adaptive refinement/Margin", p.margin, l);

  // the indicator on the owned cells
  dealii::Vector<float> indicator;
  if (p.indicator == "rotation gradient")
    indicator = postprocess::cell_rotation_gradients(fe);
  else if (p.indicator == "strain increment")
    indicator = postprocess::cell_strain_increments(fe);
  else
  {
    indicator.reinit(fe.triangulation().n_active_cells());
    for (const auto& cell : fe.triangulation().active_cell_iterators())
      if (cell->is_locally_owned())
      {
        double sum = 0;
        const auto data = fe.point_history(cell);
        for (const auto& point : data)
          sum += point->committed.accumulated_deviatoric_strain;
        indicator[cell->active_cell_index()] = sum / data.size();
      }
  }
  double local_max = 0, local_sum = 0, local_area = 0;
  for (const auto& cell : fe.triangulation().active_cell_iterators())
    if (cell->is_locally_owned())
    {
      local_max = std::max<double>(local_max, indicator[cell->active_cell_index()]);
      local_sum += indicator[cell->active_cell_index()] * cell->measure();
      local_area += cell->measure();
    }
  const double max = Utilities::MPI::max(local_max, comm);
  const double mean =
      Utilities::MPI::sum(local_sum, comm) / Utilities::MPI::sum(local_area, comm);
  if (!(max > 0) || max < p.localization_ratio * mean)
    return;

  // the threshold: Refine fraction of the maximum, raised (by bisection on
  // the global area above it) until the marked cells cover at most the
  // Marked area fraction
  const double area = Utilities::MPI::sum(local_area, comm);
  auto area_above = [&](const double t)
  {
    double a = 0;
    for (const auto& cell : fe.triangulation().active_cell_iterators())
      if (cell->is_locally_owned() && indicator[cell->active_cell_index()] >= t)
        a += cell->measure();
    return Utilities::MPI::sum(a, comm);
  };
  double threshold = p.refine_fraction * max;
  if (area_above(threshold) > p.marked_area_fraction * area)
  {
    double low = threshold, high = max;
    for (unsigned int k = 0; k < 40; ++k)
    {
      const double mid = 0.5 * (low + high);
      (area_above(mid) > p.marked_area_fraction * area ? low : high) = mid;
    }
    threshold = high;
  }

  // marked cells, then every cell within the margin of one
  std::vector<double> centres;
  for (const auto& cell : fe.triangulation().active_cell_iterators())
    if (cell->is_locally_owned() && indicator[cell->active_cell_index()] >= threshold)
      centres.insert(centres.end(), {cell->center()[0], cell->center()[1]});
  const auto gathered = Utilities::MPI::all_gather(comm, centres);
  const double bucket = std::max(margin, 1e-12);
  std::map<std::pair<long, long>, std::vector<Point<2>>> buckets;
  for (const auto& part : gathered)
    for (std::size_t k = 0; k + 1 < part.size(); k += 2)
      buckets[{long(std::floor(part[k] / bucket)),
               long(std::floor(part[k + 1] / bucket))}]
          .emplace_back(part[k], part[k + 1]);
  unsigned int flagged = 0;
  auto& mesh = fe.mesh();
  // the level of the base mesh's cells
  const int base = fe.problem().n_global_refinements();
  for (const auto& cell : mesh.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const double h = std::sqrt(cell->measure());
      // refining halves the cell: only down to the minimum size
      if (0.5 * h < h_min * (1 - 1e-9) || cell->level() >= base + int(p.maximum_levels))
        continue;
      const Point<2> c = cell->center();
      const long bx = long(std::floor(c[0] / bucket)),
                 by = long(std::floor(c[1] / bucket));
      bool near = false;
      for (long dx = -1; dx <= 1 && !near; ++dx)
        for (long dy = -1; dy <= 1 && !near; ++dy)
        {
          const auto it = buckets.find({bx + dx, by + dy});
          if (it != buckets.end())
            for (const auto& m : it->second)
              if (c.distance(m) <= margin + 0.5 * h)
              {
                near = true;
                break;
              }
        }
      if (near)
      {
        cell->set_refine_flag();
        ++flagged;
      }
    }
  const unsigned int total = Utilities::MPI::sum(flagged, comm);
  if (total == 0)
    return;
  const unsigned int before = fe.n_cells();
  fe.refine_flagged_cells();
  std::ostringstream line;
  line << "  refined " << total << " cell(s) after step " << step << ": " << before
       << " -> " << fe.n_cells() << " cells, " << fe.n_dofs() << " DoFs";
  const NewtonOutcome out = fe.restore_equilibrium(programme.detail());
  if (!out.converged)
    throw std::runtime_error("no equilibrium on the refined mesh after step " +
                             std::to_string(step) + ": " + out.reason);
  line << " (equilibrium in " << out.iterations << " iteration(s))";
  if (Utilities::MPI::this_mpi_process(comm) == 0)
    std::cout << line.str() << std::endl;
}
} // namespace cosserat::solver
