// "localization monitor": after every step, the increment of the equivalent
// deviatoric strain per cell, the width of the zone where it is at least
// half its maximum (the active band) against the cell size, and the largest
// contrast of a cell against its face neighbours. A band narrower than
// `Minimum cells across` cells, or a cell (or a line of cells) that deforms
// alone, is reported on the terminal, in summary.txt, in localization.csv
// and as cell fields, with the entries that resolve it.
#include "common/archive_io.h"
#include "common/collective_output.h"
#include "common/run_directory.h"
#include "element/generalized_strain.h"
#include "postprocess/field_queries.h"
#include "postprocess/postprocessor.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/patterns.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/trilinos_vector.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <numeric>
#include <sstream>

namespace cosserat::postprocess
{
using namespace dealii;

namespace
{
/// One cell of the active zone, gathered on rank 0.
struct ActiveCell
{
  double x, y, h, value, area;
};

/// A connected part of the active zone and its shape.
struct Zone
{
  double area = 0, width = 0, length = 0, cells_across = 0, angle = 0;
  double x = 0, y = 0, peak = 0, cell_size = 0;
  unsigned int n_cells = 0;
};

/// Connected parts (cells touching at a face or a corner) of @p cells.
std::vector<Zone> zones_of(const std::vector<ActiveCell>& cells)
{
  const std::size_t n = cells.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t i)
  {
    while (parent[i] != i)
      i = parent[i] = parent[parent[i]];
    return i;
  };
  double h_min = 1e300;
  for (const auto& c : cells)
    h_min = std::min(h_min, c.h);
  // buckets of the size of the largest cell, so that touching cells are in
  // neighbouring buckets
  double h_max = 0;
  for (const auto& c : cells)
    h_max = std::max(h_max, c.h);
  std::map<std::pair<long, long>, std::vector<std::size_t>> buckets;
  auto key = [&](const ActiveCell& c) {
    return std::make_pair(long(std::floor(c.x / h_max)), long(std::floor(c.y / h_max)));
  };
  for (std::size_t i = 0; i < n; ++i)
    buckets[key(cells[i])].push_back(i);
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto [bx, by] = key(cells[i]);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
      {
        const auto it = buckets.find({bx + dx, by + dy});
        if (it == buckets.end())
          continue;
        for (const std::size_t j : it->second)
        {
          const double reach = 0.5 * (cells[i].h + cells[j].h) + 1e-6 * h_min;
          if (j != i && std::abs(cells[i].x - cells[j].x) <= reach &&
              std::abs(cells[i].y - cells[j].y) <= reach)
            parent[find(i)] = find(j);
        }
      }
  }
  std::map<std::size_t, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < n; ++i)
    members[find(i)].push_back(i);
  std::vector<Zone> zones;
  for (const auto& [root, list] : members)
  {
    Zone z;
    double sx = 0, sy = 0, sh = 0;
    for (const std::size_t i : list)
    {
      const auto& c = cells[i];
      z.area += c.area;
      sx += c.area * c.x;
      sy += c.area * c.y;
      sh += c.area * c.h;
      if (c.value > z.peak)
        z.peak = c.value;
    }
    z.n_cells = list.size();
    z.x = sx / z.area;
    z.y = sy / z.area;
    z.cell_size = sh / z.area;
    // second moments of the cells (each a square of side h about its centre)
    double cxx = 0, cyy = 0, cxy = 0;
    for (const std::size_t i : list)
    {
      const auto& c = cells[i];
      const double dx = c.x - z.x, dy = c.y - z.y, own = c.h * c.h / 12.0;
      cxx += c.area * (dx * dx + own);
      cyy += c.area * (dy * dy + own);
      cxy += c.area * dx * dy;
    }
    cxx /= z.area;
    cyy /= z.area;
    cxy /= z.area;
    const double mean = 0.5 * (cxx + cyy),
                 diff = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
    const double major = mean + diff;
    // a rectangle of length L and width w has the major moment L^2/12 and
    // the area L w
    z.length = std::sqrt(12.0 * major);
    z.width = z.area / std::max(z.length, 1e-300);
    z.cells_across = z.width / z.cell_size;
    z.angle = 0.5 * std::atan2(2.0 * cxy, cxx - cyy) * 180.0 / M_PI;
    if (z.angle < 0)
      z.angle += 180.0;
    zones.push_back(z);
  }
  std::sort(zones.begin(), zones.end(),
            [](const Zone& a, const Zone& b) { return a.peak > b.peak; });
  return zones;
}

std::string fixed(double x, int digits)
{
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

class LocalizationMonitor : public Postprocessor
{
public:
  void parse_parameters(ParameterHandler& prm) override
  {
    min_cells = prm.get_double("Minimum cells across");
    max_contrast = prm.get_double("Maximum neighbour contrast");
    floor = prm.get_double("Contrast threshold");
  }

  void initialize(const SimulationView&) override
  {
    text = "step,lambda,max_increment,x_max,y_max,band_width,band_cells_across,"
           "band_angle,band_x,band_y,cell_size,max_contrast,x_contrast,y_contrast,"
           "zones,narrowest_cells_across,resolved\n";
  }

  void resume(const SimulationView& view) override { write(view); }

  void execute(const SimulationView& view, Messages& messages) override;

  std::vector<std::string> summary() const override
  {
    std::ostringstream s;
    s << "localization monitor: largest neighbour contrast " << std::setprecision(3)
      << worst_contrast << " (step " << worst_contrast_step << "), narrowest active band "
      << std::setprecision(3) << narrowest_cells << " cells across (step "
      << narrowest_step << "); ";
    if (unresolved_steps == 0)
      s << "no step with localization below the resolution (localization.csv)";
    else
      s << unresolved_steps << " step(s) with localization below the resolution, from "
        << "step " << first_unresolved << " to " << last_unresolved
        << " (localization.csv, cell field unresolved_localization)";
    return {s.str()};
  }

  std::vector<std::string> files() const override { return {"localization.csv"}; }

  void save(std::ostream& out) const override
  {
    using binary::put;
    put(out, text);
    put(out, worst_contrast);
    put(out, narrowest_cells);
    put(out, worst_contrast_step);
    put(out, narrowest_step);
    put(out, unresolved_steps);
    put(out, first_unresolved);
    put(out, last_unresolved);
    put(out, in_episode);
  }

  void load(std::istream& in) override
  {
    using binary::get;
    get(in, text);
    get(in, worst_contrast);
    get(in, narrowest_cells);
    get(in, worst_contrast_step);
    get(in, narrowest_step);
    get(in, unresolved_steps);
    get(in, first_unresolved);
    get(in, last_unresolved);
    get(in, in_episode);
  }

private:
  // collective: a failed write stops every rank here, before the next
  // collective call of the monitor
  void write(const SimulationView& view) const
  {
    const MPI_Comm comm = view.mpi_communicator();
    collective_output(comm,
                      [&]()
                      {
                        if (Utilities::MPI::this_mpi_process(comm) == 0)
                          write_file_atomically(
                              view.output_directory() + "/localization.csv", text);
                      });
  }

  double min_cells = 4, max_contrast = 5, floor = 0.1;
  std::string text;
  double worst_contrast = 0, narrowest_cells = 1e300;
  unsigned int worst_contrast_step = 0, narrowest_step = 0;
  unsigned int unresolved_steps = 0, first_unresolved = 0, last_unresolved = 0;
  bool in_episode = false;
};

void LocalizationMonitor::execute(const SimulationView& view, Messages& messages)
{
  const MPI_Comm comm = view.mpi_communicator();
  const auto& tria = view.triangulation();
  const unsigned int step = view.statistics().step;
  const unsigned int n_cells = tria.n_active_cells();
  Vector<float> increment(n_cells), contrast(n_cells), flagged(n_cells);
  if (step == 0)
  {
    messages.cell_fields.emplace_back("strain_increment", increment);
    messages.cell_fields.emplace_back("localization_contrast", contrast);
    messages.cell_fields.emplace_back("unresolved_localization", flagged);
    write(view);
    return;
  }

  // the step's increment on the owned and ghost cells
  increment = cell_strain_increments(view);

  // the largest increment and where it is
  double local_max = 0;
  Point<2> where;
  for (const auto& cell : tria.active_cell_iterators())
    if (cell->is_locally_owned() && increment[cell->active_cell_index()] > local_max)
    {
      local_max = increment[cell->active_cell_index()];
      where = cell->center();
    }
  const double max_increment = Utilities::MPI::max(local_max, comm);
  const unsigned int owner = Utilities::MPI::min(
      local_max == max_increment ? Utilities::MPI::this_mpi_process(comm) : 1u << 30,
      comm);
  {
    std::vector<double> w = {where[0], where[1]};
    w = Utilities::MPI::broadcast(comm, w, owner >= (1u << 30) ? 0 : owner);
    where = Point<2>(w[0], w[1]);
  }

  // contrast against the face neighbours, in x (faces 0, 1) and in y (2, 3):
  // a cell, or a one-cell-wide line of cells, deforming alone
  double local_contrast = 0;
  Point<2> contrast_at;
  for (const auto& cell : tria.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const double value = increment[cell->active_cell_index()];
      if (!(value >= floor * max_increment) || !(max_increment > 0))
        continue;
      double ratio = 0;
      for (unsigned int direction = 0; direction < 2; ++direction)
      {
        double neighbours = -1;
        for (unsigned int side = 0; side < 2; ++side)
        {
          const unsigned int f = 2 * direction + side;
          if (cell->at_boundary(f) && !cell->has_periodic_neighbor(f))
            continue;
          const bool periodic = cell->has_periodic_neighbor(f);
          const auto neighbour = cell->neighbor_or_periodic_neighbor(f);
          if (neighbour->has_children())
          {
            // the finer cells on this face
            for (unsigned int sub = 0; sub < cell->face(f)->n_children(); ++sub)
            {
              const auto child = periodic
                                     ? cell->periodic_neighbor_child_on_subface(f, sub)
                                     : cell->neighbor_child_on_subface(f, sub);
              neighbours =
                  std::max<double>(neighbours, increment[child->active_cell_index()]);
            }
          }
          else
            neighbours =
                std::max<double>(neighbours, increment[neighbour->active_cell_index()]);
        }
        if (neighbours >= 0)
          ratio = std::max(ratio, value / std::max(neighbours, 1e-300 * max_increment));
      }
      contrast[cell->active_cell_index()] = ratio;
      if (ratio > local_contrast)
      {
        local_contrast = ratio;
        contrast_at = cell->center();
      }
    }
  const double step_contrast = Utilities::MPI::max(local_contrast, comm);
  {
    const unsigned int r = Utilities::MPI::min(
        local_contrast == step_contrast ? Utilities::MPI::this_mpi_process(comm)
                                        : 1u << 30,
        comm);
    std::vector<double> w = {contrast_at[0], contrast_at[1]};
    w = Utilities::MPI::broadcast(comm, w, r >= (1u << 30) ? 0 : r);
    contrast_at = Point<2>(w[0], w[1]);
  }

  // the active zone (increment at least half the maximum) and its parts,
  // on rank 0
  std::vector<double> mine;
  for (const auto& cell : tria.active_cell_iterators())
    if (cell->is_locally_owned() && max_increment > 0 &&
        increment[cell->active_cell_index()] >= 0.5 * max_increment)
    {
      const double h = std::sqrt(cell->measure());
      mine.insert(mine.end(),
                  {cell->center()[0], cell->center()[1], h,
                   double(increment[cell->active_cell_index()]), cell->measure()});
    }
  const auto gathered = Utilities::MPI::gather(comm, mine, 0);
  // main zone: width, cells across, angle, x, y, cell size; number of zones;
  // the narrowest significant zone: cells across, width, x, y, cell size
  std::vector<double> result(12, 0.0);
  std::vector<Zone> zones;
  if (Utilities::MPI::this_mpi_process(comm) == 0)
  {
    std::vector<ActiveCell> cells;
    for (const auto& part : gathered)
      for (std::size_t k = 0; k + 4 < part.size(); k += 5)
        cells.push_back({part[k], part[k + 1], part[k + 2], part[k + 3], part[k + 4]});
    zones = zones_of(cells);
    if (!zones.empty())
    {
      const Zone& z = zones.front();
      result = {z.width,
                z.cells_across,
                z.angle,
                z.x,
                z.y,
                z.cell_size,
                double(zones.size()),
                1e300,
                0,
                0,
                0,
                0};
      // a zone counts when it holds a tenth of the largest zone's area at
      // least: fragments of the active zone at a band's ends are not bands
      double largest = 0;
      for (const auto& zone : zones)
        largest = std::max(largest, zone.area);
      for (const auto& zone : zones)
        if (zone.area >= 0.1 * largest && zone.cells_across < result[7])
          result = {result[0],  result[1], result[2], result[3],
                    result[4],  result[5], result[6], zone.cells_across,
                    zone.width, zone.x,    zone.y,    zone.cell_size};
    }
  }
  result = Utilities::MPI::broadcast(comm, result, 0);
  const double narrowest = result[7];
  const bool narrow = max_increment > 0 && narrowest < min_cells;
  const bool spike = step_contrast > max_contrast;
  const bool resolved = !narrow && !spike;

  // flag the cells of the narrow zones and the spiking cells
  if (!resolved)
  {
    std::vector<double> narrow_zones; // x, y, reach of every narrow zone
    double largest = 0;
    for (const auto& z : zones)
      largest = std::max(largest, z.area);
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      for (const auto& z : zones)
        if (z.cells_across < min_cells && z.area >= 0.1 * largest)
          narrow_zones.insert(narrow_zones.end(),
                              {z.x, z.y, 0.5 * z.length + z.cell_size});
    narrow_zones = Utilities::MPI::broadcast(comm, narrow_zones, 0);
    for (const auto& cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
      {
        const unsigned int i = cell->active_cell_index();
        bool in_narrow = false;
        for (std::size_t k = 0; k + 2 < narrow_zones.size(); k += 3)
          in_narrow =
              in_narrow ||
              (increment[i] >= 0.5 * max_increment &&
               cell->center().distance(Point<2>(narrow_zones[k], narrow_zones[k + 1])) <=
                   narrow_zones[k + 2]);
        if (in_narrow || contrast[i] > max_contrast)
          flagged[i] = 1;
      }
  }

  std::ostringstream row;
  row << std::setprecision(8) << step << "," << view.statistics().lambda << ","
      << max_increment << "," << where[0] << "," << where[1] << "," << result[0] << ","
      << result[1] << "," << result[2] << "," << result[3] << "," << result[4] << ","
      << result[5] << "," << step_contrast << "," << contrast_at[0] << ","
      << contrast_at[1] << "," << result[6] << ","
      << (max_increment > 0 ? result[7] : 0.0) << "," << (resolved ? 1 : 0) << "\n";
  text += row.str();
  write(view);

  if (step_contrast > worst_contrast)
  {
    worst_contrast = step_contrast;
    worst_contrast_step = step;
  }
  if (max_increment > 0 && narrowest < narrowest_cells)
  {
    narrowest_cells = narrowest;
    narrowest_step = step;
  }
  if (!resolved)
  {
    ++unresolved_steps;
    if (first_unresolved == 0)
      first_unresolved = step;
    last_unresolved = step;
  }
  if (!resolved && !in_episode)
  {
    // name the place and the entries that resolve it
    unsigned int material = 0;
    for (const auto& cell : tria.active_cell_iterators())
      if (cell->is_locally_owned() && cell->point_inside(spike ? contrast_at : where))
        material = cell->material_id();
    material = Utilities::MPI::max(material, comm);
    const auto sections = view.problem().material_sections();
    const std::string section = material < sections.size() ? sections[material] : "";
    const double l =
        view.law(std::min(material, view.n_materials() - 1)).internal_length();
    std::ostringstream w;
    w << "step " << step << ": ";
    if (spike)
      w << "one cell (or a line of cells) at (" << fixed(contrast_at[0], 2) << ", "
        << fixed(contrast_at[1], 2) << ") mm deforms " << std::setprecision(3)
        << step_contrast << " times more than its neighbours (limit " << max_contrast
        << ")";
    if (spike && narrow)
      w << "; ";
    if (narrow)
      w << "the active band at (" << fixed(result[9], 2) << ", " << fixed(result[10], 2)
        << ") mm is " << fixed(result[8], 3) << " mm wide, " << std::setprecision(3)
        << narrowest << " cells of " << fixed(result[11], 3) << " mm (fewer than "
        << min_cells << ")";
    w << ": the localization is not resolved by the mesh. Use smaller cells there ("
      << (view.problem().mesh_size_entry().empty() ? std::string("the mesh size")
                                                   : view.problem().mesh_size_entry())
      << "; h <= l/4 = " << fixed(l / 4, 3) << " mm)";
    if (!section.empty())
      w << " or a larger " << section << "/Internal length (now " << l << " mm)";
    w << "; see localization.csv";
    messages.warnings.push_back(w.str());
  }
  in_episode = !resolved;
  messages.cell_fields.emplace_back("strain_increment", increment);
  messages.cell_fields.emplace_back("localization_contrast", contrast);
  messages.cell_fields.emplace_back("unresolved_localization", flagged);
}
} // namespace
} // namespace cosserat::postprocess

COSSERAT_REGISTER_POSTPROCESSOR(
    localization_monitor,
    {"localization monitor",
     "after every step, the increment of the equivalent deviatoric strain per cell, "
     "the width of the zone where it is at least half its maximum against the cell "
     "size, and the largest contrast of a cell against its face neighbours; warns "
     "when a band is narrower than 'Minimum cells across' cells or a cell deforms "
     "alone (localization.csv; cell fields strain_increment, localization_contrast, "
     "unresolved_localization)",
     [](dealii::ParameterHandler& prm)
     {
       prm.declare_entry("Minimum cells across", "4", dealii::Patterns::Double(0),
                         "Warn when a zone where the step's equivalent deviatoric strain "
                         "increment is at least half its maximum is narrower than this "
                         "many cells [-].");
       prm.declare_entry(
           "Maximum neighbour contrast", "5", dealii::Patterns::Double(1),
           "Warn when a cell's increment exceeds this many times the larger of its two "
           "face neighbours' in x or in y: a cell, or a line of cells, deforming alone "
           "[-].");
       prm.declare_entry("Contrast threshold", "0.1", dealii::Patterns::Double(0, 1),
                         "Only cells whose increment is at least this fraction of the "
                         "step's largest are checked for contrast [-].");
     },
     [] { return std::make_unique<cosserat::postprocess::LocalizationMonitor>(); }})
