// PROPS -> law for the exported umat_ and uel_ (law_from_props.h).
#include "abaqus/export/law_from_props.h"

#include "material/calibration.h"
#include "material/elastic_law.h"
#include "material/hypoplastic_law.h"
#include "material/wu_calibration.h"
#include "material/wu_law.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace cosserat::abaqus
{
namespace
{
PropsLaw build(const std::vector<double>& p, bool polar)
{
  PropsLaw out;
  auto at = [&](unsigned int i, double fallback) // 1-based, as in the docs
  { return i <= p.size() ? p[i - 1] : fallback; };
  auto refuse = [&](const std::string& why)
  {
    out.law.reset();
    out.error = why;
    return out;
  };
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i]))
      return refuse("PROPS(" + std::to_string(i + 1) + ") is not finite");
  if (p.size() < 6)
    return refuse("NPROPS = " + std::to_string(p.size()) +
                  ": at least 6 PROPS are needed (law, how the constants are given, "
                  "four constants)");
  const int law = static_cast<int>(std::lround(p[0]));
  const int given = static_cast<int>(std::lround(p[1]));
  if (law < 1 || law > (polar ? 4 : 3))
    return refuse("PROPS(1) = " + std::to_string(p[0]) +
                  ": the law must be 1 (eq. 3.27), "
                  "2 (with the void ratio), 3 (Wu, eq. 3.24)" +
                  (polar ? std::string(" or 4 (micropolar elasticity)") : std::string()));
  if (law != 4 && (given < 0 || given > (law == 3 ? 1 : 2)))
    return refuse("PROPS(2) = " + std::to_string(p[1]) +
                  ": the constants are given as 0 (C1..C4), 1 (triaxial quantities)" +
                  (law == 3 ? std::string() : std::string(" or 2 (biaxial quantities)")));
  out.e0 = at(7, 0.6);
  material::IntegrationControls controls;
  if (at(11, 0) != 0)
    controls.tolerance = at(11, 0);
  if (at(12, 0) != 0)
    controls.max_substeps = static_cast<unsigned int>(std::lround(at(12, 0)));
  if (at(13, 0) != 0)
    controls.minimum_pressure = at(13, 0);
  if (!(controls.tolerance > 0 && controls.tolerance <= 0.1))
    return refuse("PROPS(11): the tolerance must lie in (0, 0.1]");
  if (!(at(12, 0) >= 0 && controls.max_substeps >= 1))
    return refuse("PROPS(12): the largest number of substeps must be >= 1");
  if (!(controls.minimum_pressure > 0))
    return refuse("PROPS(13): the minimum mean pressure must be > 0");
  out.min_pressure = controls.minimum_pressure;
  if (polar)
  {
    out.internal_length = at(14, 1.0);
    out.bbar = at(15, 1.0) != 0;
    out.initial_stress = at(16, 0.0);
    if (!(out.internal_length > 0))
      return refuse("PROPS(14): the internal length must be > 0");
  }
  const double l = out.internal_length;
  try
  {
    if (law == 4)
    {
      material::ElasticConstants c;
      c.lambda = p[2];
      c.mu = p[3];
      c.mu_c = p[4];
      if (!(c.mu > 0 && c.mu_c >= 0 && c.lambda + c.mu > 0))
        return refuse("PROPS(3..5): micropolar elasticity needs mu > 0, mu_c >= 0 and "
                      "lambda + mu > 0");
      out.law = std::make_shared<material::MicropolarElasticLaw>(c, l);
      return out;
    }
    material::TriaxialQuantities q;
    q.stiffness_ratio = p[2];
    q.friction_angle = p[3];
    q.dilatancy_angle = p[4];
    q.poisson_ratio = p[5];
    if (law == 3)
    {
      material::WuConstants c{p[2], p[3], p[4], p[5]};
      if (given == 1)
      {
        const std::string problem = material::check_triaxial_quantities(q);
        if (!problem.empty())
          return refuse("PROPS(3..6): " + problem);
        c = material::calibrate_wu(q);
      }
      if (!(c.C1 < 0))
        return refuse("PROPS(3): C1 must be negative");
      out.law = std::make_shared<material::MicropolarWuLaw>(c, l, controls);
      return out;
    }
    material::HypoplasticConstants c{p[2], p[3], p[4], p[5]};
    if (given == 1)
    {
      const std::string problem = material::check_triaxial_quantities(q);
      if (!problem.empty())
        return refuse("PROPS(3..6): " + problem);
      c = material::calibrate(q);
    }
    else if (given == 2)
    {
      material::BiaxialQuantities b;
      b.stiffness_ratio = q.stiffness_ratio;
      b.friction_angle = q.friction_angle;
      b.dilatancy_angle = q.dilatancy_angle;
      b.poisson_ratio = q.poisson_ratio;
      const std::string problem = material::check_biaxial_quantities(b);
      if (!problem.empty())
        return refuse("PROPS(3..6): " + problem);
      c = material::calibrate_biaxial_unique(b).constants;
    }
    if (!(c.C1 < 0))
      return refuse("PROPS(3): C1 must be negative");
    if (law == 1)
    {
      out.law = std::make_shared<material::MicropolarHypoplasticLaw>(c, l, controls);
      return out;
    }
    if (p.size() < 10)
      return refuse("law 2 needs PROPS(8..10) = e_c, e_min, a (NPROPS >= 10)");
    material::VoidRatioDependence vr;
    vr.critical_void_ratio = p[7];
    vr.minimum_void_ratio = p[8];
    vr.a = p[9];
    if (!(vr.minimum_void_ratio >= 0 && vr.minimum_void_ratio < vr.critical_void_ratio))
      return refuse("PROPS(8..9): 0 <= e_min < e_c is needed");
    out.law = std::make_shared<material::MicropolarHypoplasticLaw>(c, l, vr, controls);
    return out;
  }
  catch (const std::exception& e)
  {
    return refuse(std::string("the calibration failed: ") + e.what());
  }
}
} // namespace

const PropsLaw& law_from_props(const double* props, int nprops, bool polar)
{
  using Key = std::pair<bool, std::vector<double>>;
  thread_local std::map<Key, PropsLaw> cache;
  thread_local const std::pair<const Key, PropsLaw>* last = nullptr;
  const std::size_t n = std::max(nprops, 0);
  // most calls repeat the PROPS of the call before: compare without copying
  if (last && last->first.first == polar && last->first.second.size() == n &&
      std::equal(props, props + n, last->first.second.begin()))
    return last->second;
  Key key(polar, std::vector<double>(props, props + n));
  auto it = cache.find(key);
  if (it == cache.end())
    it = cache.emplace(key, build(key.second, polar)).first;
  last = &*it;
  return it->second;
}

void report_once(const std::string& message)
{
  static std::mutex m;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(m);
  if (seen.insert(message).second)
    std::cerr << "libcosserat_abaqus: " << message << std::endl;
}
} // namespace cosserat::abaqus
