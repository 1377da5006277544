#include "problems/initial_state_file.h"

#include "common/csv_table.h"
#include "common/input_error.h"
#include "common/text.h"
#include "common/vtu_reader.h"

#include <deal.II/base/patterns.h>
#include <deal.II/base/table.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace cosserat::problems
{
using dealii::Point;

namespace
{
const std::string file_entry = "Void ratio field/File";

std::vector<InitialValueSample> read_csv(const std::string& path)
{
  const CsvTable table = read_csv_table(path, {{"x"}, {"y"}, {"e", "void_ratio"}});
  std::vector<InitialValueSample> samples;
  for (std::size_t r = 0; r < table.rows.size(); ++r)
    samples.push_back({Point<2>(table.rows[r][0], table.rows[r][1]), table.rows[r][2],
                       table.origin(r)});
  return samples;
}

std::vector<InitialValueSample> read_vtu(const std::string& path)
{
  const VtuFile vtu(path);
  const std::string& where = vtu.where();
  auto point = [&](std::size_t i)
  { return Point<2>(vtu.coordinate(i, 0), vtu.coordinate(i, 1)); };
  std::vector<Point<2>> centres(vtu.n_cells());
  for (std::size_t c = 0; c < vtu.n_cells(); ++c)
  {
    const auto ids = vtu.cell_points(c);
    for (const std::size_t v : ids)
      centres[c] += point(v);
    centres[c] /= double(ids.size());
  }
  std::vector<InitialValueSample> samples;
  std::vector<double> e;
  if (vtu.point_array("void_ratio", e))
  {
    // a point field constant on every cell is a cell field written per point
    // (deal.II's DataOut writes cell data so): one sample per cell centre
    bool per_cell = vtu.n_cells() > 0;
    for (std::size_t c = 0; c < vtu.n_cells() && per_cell; ++c)
    {
      const auto ids = vtu.cell_points(c);
      for (const std::size_t v : ids)
        per_cell = per_cell && std::abs(e[v] - e[ids.front()]) <=
                                   1e-12 * std::max(1.0, std::abs(e[ids.front()]));
    }
    if (per_cell)
      for (std::size_t c = 0; c < vtu.n_cells(); ++c)
        samples.push_back({centres[c], e[vtu.cell_points(c).front()],
                           where + ", cell " + std::to_string(c)});
    else
      for (std::size_t i = 0; i < vtu.n_points(); ++i)
        samples.push_back({point(i), e[i], where + ", point " + std::to_string(i)});
  }
  else if (vtu.cell_array("void_ratio", e))
  {
    if (vtu.n_cells() == 0)
      throw InputError(where + ": a cell field but no cell connectivity and offsets");
    for (std::size_t c = 0; c < vtu.n_cells(); ++c)
      samples.push_back({centres[c], e[c], where + ", cell " + std::to_string(c)});
  }
  else
    throw InputError(where + ": no point or cell field named void_ratio");
  for (const auto& s : samples)
    if (!std::isfinite(s.value))
      throw InputError(s.origin + ": the void ratio is not a finite number");
  if (samples.empty())
    throw InputError(where + ": no values");
  return samples;
}

std::vector<double> distinct(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  const double span = v.empty() ? 0 : v.back() - v.front();
  for (const double x : v)
    if (out.empty() || x - out.back() > 1e-9 * (1.0 + span))
      out.push_back(x);
  return out;
}

std::size_t index_of(const std::vector<double>& axis, double x)
{
  const auto it =
      std::lower_bound(axis.begin(), axis.end(), x - 1e-9 * (1.0 + std::abs(x)));
  return std::size_t(it - axis.begin());
}
} // namespace

std::vector<InitialValueSample> read_void_ratio_file(const std::string& path)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError("entry '" + file_entry + "': file '" + path + "' does not exist");
  if (fs::is_directory(path, ec))
    throw InputError("entry '" + file_entry + "': '" + path +
                     "' is a directory, not a file");
  std::ifstream probe(path);
  if (!probe)
    throw InputError("entry '" + file_entry + "': file '" + path + "' cannot be read");
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".vtu")
    return read_vtu(path);
  if (ext == ".csv" || ext == ".txt")
    return read_csv(path);
  throw InputError("entry '" + file_entry + "': '" + path +
                   "' has neither the extension .csv nor .vtu");
}

SampledVoidRatio::SampledVoidRatio(std::vector<InitialValueSample> samples_in,
                                   bool inverse_distance, unsigned int neighbours)
    : samples(std::move(samples_in)), inverse_distance(inverse_distance),
      neighbours(neighbours)
{
  std::vector<double> xs, ys;
  for (const auto& s : samples)
  {
    xs.push_back(s.location[0]);
    ys.push_back(s.location[1]);
  }
  const auto gx = distinct(xs), gy = distinct(ys);
  if (gx.size() >= 2 && gy.size() >= 2 && gx.size() * gy.size() == samples.size())
  {
    dealii::Table<2, double> values(gx.size(), gy.size());
    dealii::Table<2, bool> seen(gx.size(), gy.size());
    bool complete = true;
    for (const auto& s : samples)
    {
      const std::size_t i = index_of(gx, s.location[0]), j = index_of(gy, s.location[1]);
      complete = complete && !seen(i, j);
      seen(i, j) = true;
      values(i, j) = s.value;
    }
    if (complete)
    {
      grid = std::make_unique<dealii::Functions::InterpolatedTensorProductGridData<2>>(
          std::array<std::vector<double>, 2>{{gx, gy}}, values);
      return;
    }
  }
  // buckets of about two samples each
  x_min = *std::min_element(xs.begin(), xs.end());
  y_min = *std::min_element(ys.begin(), ys.end());
  const double wx = std::max(*std::max_element(xs.begin(), xs.end()) - x_min, 1e-9);
  const double wy = std::max(*std::max_element(ys.begin(), ys.end()) - y_min, 1e-9);
  bucket_size = std::max(std::sqrt(2.0 * wx * wy / samples.size()), 1e-9);
  nbx = unsigned(wx / bucket_size) + 1;
  nby = unsigned(wy / bucket_size) + 1;
  buckets.assign(std::size_t(nbx) * nby, {});
  for (unsigned int k = 0; k < samples.size(); ++k)
  {
    const unsigned int i = std::min(nbx - 1, unsigned((xs[k] - x_min) / bucket_size));
    const unsigned int j = std::min(nby - 1, unsigned((ys[k] - y_min) / bucket_size));
    buckets[std::size_t(j) * nbx + i].push_back(k);
  }
}

double SampledVoidRatio::value(const Point<2>& x) const
{
  return grid ? grid->value(x) : scattered(x);
}

double SampledVoidRatio::scattered(const Point<2>& x) const
{
  const unsigned int want =
      inverse_distance ? std::min<unsigned int>(neighbours, samples.size()) : 1u;
  const int ci =
      std::clamp(int(std::floor((x[0] - x_min) / bucket_size)), 0, int(nbx) - 1);
  const int cj =
      std::clamp(int(std::floor((x[1] - y_min) / bucket_size)), 0, int(nby) - 1);
  // rings of buckets until the want-th nearest is closer than the next ring
  std::vector<std::pair<double, unsigned int>> found;
  for (int ring = 0;; ++ring)
  {
    for (int j = cj - ring; j <= cj + ring; ++j)
      for (int i = ci - ring; i <= ci + ring; ++i)
      {
        if (std::max(std::abs(i - ci), std::abs(j - cj)) != ring || i < 0 || j < 0 ||
            i >= int(nbx) || j >= int(nby))
          continue;
        for (const unsigned int k : buckets[std::size_t(j) * nbx + i])
          found.emplace_back(x.distance(samples[k].location), k);
      }
    std::sort(found.begin(), found.end());
    // every sample outside the rings searched is farther than this
    const double reach = ring * bucket_size;
    const bool all = ring > int(std::max(nbx, nby));
    if (all || (found.size() >= want && found[want - 1].first <= reach))
      break;
  }
  if (found.front().first < 1e-12 || want == 1)
    return samples[found.front().second].value;
  double sw = 0, swv = 0;
  for (unsigned int k = 0; k < want && k < found.size(); ++k)
  {
    const double w = 1.0 / (found[k].first * found[k].first);
    sw += w;
    swv += w * samples[found[k].second].value;
  }
  return swv / sw;
}
} // namespace cosserat::problems

COSSERAT_REGISTER_INITIAL_STATE(
    file,
    {"file", "a CSV (x,y,e) or VTU (void_ratio) file",
     [](dealii::ParameterHandler& prm)
     {
       namespace Patterns = dealii::Patterns;
       prm.declare_entry("File", "", Patterns::Anything(),
                         "CSV with a header naming x, y [mm] and e (or void_ratio), one "
                         "point per line, or a .vtu with a point or cell field "
                         "void_ratio. Relative to the parameter file's folder.");
       prm.declare_entry("Scattered interpolation", "inverse distance",
                         Patterns::Selection("inverse distance|nearest"),
                         "For file data that are not a complete rectilinear grid: "
                         "inverse distance weighting (power 2) of the nearest samples, "
                         "or the nearest sample. A grid is always interpolated "
                         "bilinearly.");
       prm.declare_entry("Neighbours", "8", Patterns::Integer(1, 64),
                         "Samples used by inverse distance weighting [-].");
     },
     [](dealii::ParameterHandler& prm, const cosserat::problems::InitialStateContext& c)
     {
       namespace fs = std::filesystem;
       std::string file = cosserat::trim(prm.get("File"));
       if (file.empty())
         cosserat::throw_bad_entry(c.section + "/File", "",
                                   "a CSV or VTU file name when Type = file");
       if (fs::path(file).is_relative() && !c.base_directory.empty())
         file = (fs::path(c.base_directory) / file).string();
       return std::make_unique<cosserat::problems::SampledVoidRatio>(
           cosserat::problems::read_void_ratio_file(file),
           prm.get("Scattered interpolation") == "inverse distance",
           unsigned(prm.get_integer("Neighbours")));
     }})
