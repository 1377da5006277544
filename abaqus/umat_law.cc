// The Abaqus UMAT host law (umat_law.h).
#include "abaqus/umat_law.h"

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

namespace cosserat::abaqus
{
using material::c11;
using material::c12;
using material::c21;
using material::c22;
using material::c33;
using material::IntegrationResult;
using material::n_generalized;
using material::State;
using material::Status;
using material::StrainIncrement;
using material::Tangent;

namespace
{
/// One lock for every UMAT call: Fortran UMATs keep SAVE and COMMON data,
/// so a host with threads must not enter them twice at once.
std::mutex& umat_mutex()
{
  static std::mutex m;
  return m;
}

IntegrationResult failed(const char* message, double factor)
{
  IntegrationResult r;
  r.status = Status::failure;
  r.message = message;
  r.step_factor = factor;
  return r;
}

bool all_finite(const double* x, int n)
{
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i]))
      return false;
  return true;
}

/// F = I + eps with the symmetric small strain (11, 22, 33, engineering 12),
/// column-major 3x3.
void small_strain_gradient(const double* strain, double* F)
{
  std::fill(F, F + 9, 0.0);
  F[0] = 1.0 + strain[0];
  F[4] = 1.0 + strain[1];
  F[8] = 1.0 + strain[2];
  F[3] = F[1] = 0.5 * strain[3];
}
} // namespace

void* load_symbol(const std::string& path, const std::string& symbol)
{
  static std::mutex m;
  static std::map<std::string, void*> handles;
  std::lock_guard<std::mutex> lock(m);
  void*& handle = handles[path];
  if (!handle)
  {
    handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle)
    {
      const char* why = dlerror();
      handles.erase(path);
      throw std::runtime_error("cannot load the shared library '" + path +
                               "': " + (why ? why : "unknown error"));
    }
  }
  dlerror();
  void* f = dlsym(handle, symbol.c_str());
  if (!f)
  {
    const char* why = dlerror();
    throw std::runtime_error(
        "the shared library '" + path + "' has no symbol '" + symbol + "' (" +
        (why ? why : "not found") +
        "); Fortran compilers add an underscore and use lower case: SUBROUTINE "
        "UMAT is 'umat_' (list the symbols with: nm -D " +
        path + ")");
  }
  return f;
}

/// The arrays of one call, in the UMAT's units.
struct UmatLaw::Call
{
  std::array<double, 6> stress{}, stran{}, dstran{}, ddsddt{}, drplde{};
  std::array<double, 36> ddsdde{};
  std::vector<double> statev;
  double sse = 0, spd = 0, scd = 0, rpl = 0, drpldt = 0;
  std::array<double, 2> time{};
  double dtime = 1.0;
  std::array<double, 3> coords{};
  std::array<double, 9> dfgrd0{}, dfgrd1{};
  double celent = 1.0;
  double pnewdt = std::numeric_limits<double>::max();
  int noel = 1, npt = 1, kinc = 1;
  std::array<int, 4> jstep{1, 1, 0, 0};
};

UmatLaw::UmatLaw(const UmatSettings& settings) : s(settings)
{
  if (s.ntens != 4 && s.ntens != 6)
    throw std::invalid_argument("NTENS must be 4 or 6");
  if (s.material_name.size() > cmname_length)
    throw std::invalid_argument("the material name (CMNAME) has more than 80 characters");
  if (s.statev_names.size() != s.initial_statev.size())
    throw std::invalid_argument("one name per state variable");
  umat = reinterpret_cast<UmatFunction*>(load_symbol(s.library, s.symbol));
  std::fill(cmname, cmname + cmname_length, ' ');
  std::memcpy(cmname, s.material_name.data(), s.material_name.size());
  n_statev = s.initial_statev.size();
  i_strain = n_statev;
  i_energy = i_strain + 4;
  i_shear = i_energy + 3;
  i_stress_out = i_shear + 1;
  n_internal = i_stress_out + (s.ntens == 6 ? 2 : 0);
}

std::vector<material::InternalVariable> UmatLaw::internal_variables() const
{
  std::vector<material::InternalVariable> v;
  for (unsigned int i = 0; i < n_statev; ++i)
    v.push_back({s.statev_names[i], "-",
                 "STATEV(" + std::to_string(i + 1) + ") of the UMAT",
                 s.initial_statev[i]});
  for (const char* c : {"11", "22", "33", "12"})
    v.push_back({std::string("umat_strain_") + c, "-",
                 std::string("total strain ") + c +
                     " passed as STRAN (12: engineering shear E12 + E21)",
                 0.0});
  for (const char* e : {"sse", "spd", "scd"})
    v.push_back({std::string("umat_") + e, "kPa",
                 std::string("the UMAT's energy density ") + e, 0.0});
  v.push_back({"umat_shear_modulus", "kPa",
               "shear modulus G of the micropolar terms (DDSDDE(4,4) or given)", 0.0});
  if (s.ntens == 6)
    for (const char* c : {"13", "23"})
      v.push_back({std::string("umat_stress_") + c, "kPa",
                   std::string("stress ") + c + " the UMAT returned (NTENS = 6)", 0.0});
  return v;
}

bool UmatLaw::call(Call& c) const noexcept
{
  const int ndi = 3, nshr = s.ntens - 3, ntens = s.ntens;
  const int nstatv = n_statev, nprops = s.props.size();
  const int layer = 1, kspt = 1;
  const double temp = 0, dtemp = 0, predef = 0, dpred = 0;
  static const double drot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  // never a null pointer, even for NSTATV = 0 or NPROPS = 0
  double statev_dummy = 0;
  const double props_dummy = 0;
  double* statev = c.statev.empty() ? &statev_dummy : c.statev.data();
  const double* props = s.props.empty() ? &props_dummy : s.props.data();
  {
    std::lock_guard<std::mutex> lock(umat_mutex());
    umat(c.stress.data(), statev, c.ddsdde.data(), &c.sse, &c.spd, &c.scd, &c.rpl,
         c.ddsddt.data(), c.drplde.data(), &c.drpldt, c.stran.data(), c.dstran.data(),
         c.time.data(), &c.dtime, &temp, &dtemp, &predef, &dpred, cmname, &ndi, &nshr,
         &ntens, &nstatv, props, &nprops, c.coords.data(), drot, &c.pnewdt, &c.celent,
         c.dfgrd0.data(), c.dfgrd1.data(), &c.noel, &c.npt, &layer, &kspt, c.jstep.data(),
         &c.kinc, cmname_length);
  }
  return all_finite(c.stress.data(), ntens) && all_finite(c.statev.data(), nstatv) &&
         all_finite(c.ddsdde.data(), ntens * ntens) && std::isfinite(c.sse) &&
         std::isfinite(c.spd) && std::isfinite(c.scd) && !std::isnan(c.pnewdt);
}

void UmatLaw::initialize_state(State& st) const
{
  MaterialLaw::initialize_state(st);
  if (s.void_ratio_statev > 0)
    st.internal[s.void_ratio_statev - 1] = st.void_ratio;
  if (s.shear_modulus_source == ShearModulusSource::given)
  {
    st.internal[i_shear] = s.shear_modulus;
    return;
  }
  // G from the UMAT's response to a zero strain increment at this state
  Call c;
  c.statev.assign(st.internal.begin(), st.internal.begin() + n_statev);
  c.stress = {st.stress[c11],
              st.stress[c22],
              st.stress[c33],
              0.5 * (st.stress[c12] + st.stress[c21]),
              0,
              0};
  for (double& x : c.stress)
    x *= s.stress_scale;
  small_strain_gradient(c.stran.data(), c.dfgrd0.data());
  c.dfgrd1 = c.dfgrd0;
  c.kinc = 0;
  if (call(c))
  {
    const double G = c.ddsdde[3 + 3 * s.ntens] / s.stress_scale;
    if (G > 0 && std::isfinite(G))
      st.internal[i_shear] = G;
  }
}

IntegrationResult UmatLaw::integrate(const State& start, const StrainIncrement& increment,
                                     State& end, Tangent* tangent) const noexcept
{
  return integrate_at(material::PointContext{}, start, increment, end, tangent, 0);
}

void UmatLaw::fallback_tangent(const State& start, Tangent& K) const
{
  // a finite, positive diagonal: the host cuts the increment anyway
  const double G = start.internal.size() == n_internal &&
                           std::isfinite(start.internal[i_shear]) &&
                           start.internal[i_shear] > 0
                       ? start.internal[i_shear]
                       : 1.0;
  K = Tangent{};
  for (unsigned int i = 0; i < n_generalized; ++i)
    K(i, i) = i < material::n_stress ? 2.0 * G
                                     : 2.0 * G * s.internal_length * s.internal_length;
}

IntegrationResult UmatLaw::integrate_at(const material::PointContext& where,
                                        const State& start,
                                        const StrainIncrement& increment, State& end,
                                        Tangent* tangent, unsigned int) const noexcept
{
  end = start;
  auto fail = [&](const char* message, double factor)
  {
    end = start;
    if (tangent)
      fallback_tangent(start, *tangent);
    return failed(message, factor);
  };
  if (start.internal.size() != n_internal)
    return fail("the state does not hold the UMAT host's internal variables (the host "
                "did not call initialize_state)",
                0.25);
  if (!material::is_finite(start) ||
      [&]
      {
        for (unsigned int i = 0; i < n_generalized; ++i)
          if (!std::isfinite(increment[i]))
            return true;
        return false;
      }())
    return fail("non-finite value in the start state or the strain increment", 0.25);

  const double scale = s.stress_scale, inv_scale = 1.0 / scale;
  const auto& in = start.internal;
  Call c;
  c.statev.assign(in.begin(), in.begin() + n_statev);
  c.stress = {start.stress[c11],
              start.stress[c22],
              start.stress[c33],
              0.5 * (start.stress[c12] + start.stress[c21]),
              0,
              0};
  if (s.ntens == 6)
  {
    c.stress[4] = in[i_stress_out];
    c.stress[5] = in[i_stress_out + 1];
  }
  for (double& x : c.stress)
    x *= scale;
  const std::array<double, 6> in_stress = c.stress;
  for (int k = 0; k < 4; ++k)
    c.stran[k] = in[i_strain + k];
  c.dstran = {increment.strain[c11],
              increment.strain[c22],
              increment.strain[c33],
              increment.strain[c12] + increment.strain[c21],
              0,
              0};
  c.sse = in[i_energy] * scale;
  c.spd = in[i_energy + 1] * scale;
  c.scd = in[i_energy + 2] * scale;
  c.time = {where.time, where.time};
  c.dtime = where.time_increment;
  c.coords = where.coordinates;
  c.celent = where.characteristic_length;
  c.noel = static_cast<int>(where.element);
  c.npt = static_cast<int>(where.point);
  c.kinc = static_cast<int>(where.increment);
  c.jstep[0] = static_cast<int>(where.step);
  std::array<double, 4> stran1;
  for (int k = 0; k < 4; ++k)
    stran1[k] = c.stran[k] + c.dstran[k];
  small_strain_gradient(c.stran.data(), c.dfgrd0.data());
  small_strain_gradient(stran1.data(), c.dfgrd1.data());

  if (!call(c))
    return fail("the UMAT returned a non-finite STRESS, STATEV, DDSDDE, energy or PNEWDT",
                0.25);
  if (c.pnewdt < 1.0)
    return fail("the UMAT asked for a smaller increment (PNEWDT < 1)",
                std::max(c.pnewdt, 0.01));

  const int n = s.ntens;
  auto D = [&](int i, int j) { return c.ddsdde[i + j * n] * inv_scale; };
  // G and mu_c of the micropolar terms: given, or DDSDDE(4,4) of the previous
  // increment (of this one if the state has none yet)
  double G = s.shear_modulus;
  double G_next = s.shear_modulus;
  if (s.shear_modulus_source == ShearModulusSource::ddsdde)
  {
    const double G_now = D(3, 3);
    G = in[i_shear] > 0 ? in[i_shear] : G_now;
    G_next = G_now > 0 ? G_now : G;
    if (!(G > 0))
      return fail("the UMAT's DDSDDE(4,4) is not positive: no shear modulus for the "
                  "micropolar terms (give one: Micropolar shear modulus from = given)",
                  0.25);
  }
  const double mu_c = s.cosserat_ratio * G;
  const double l2 = s.internal_length * s.internal_length;

  // increments added to the start values, so that a zero increment leaves
  // the state unchanged to the last bit
  end.stress[c11] = start.stress[c11] + (c.stress[0] - in_stress[0]) * inv_scale;
  end.stress[c22] = start.stress[c22] + (c.stress[1] - in_stress[1]) * inv_scale;
  end.stress[c33] = start.stress[c33] + (c.stress[2] - in_stress[2]) * inv_scale;
  const double d_sym = (c.stress[3] - in_stress[3]) * inv_scale;
  const double d_skew = mu_c * (increment.strain[c12] - increment.strain[c21]);
  end.stress[c12] = start.stress[c12] + d_sym + d_skew;
  end.stress[c21] = start.stress[c21] + d_sym - d_skew;
  for (unsigned int i = 0; i < material::n_couple; ++i)
    end.couple_stress[i] =
        start.couple_stress[i] + l2 * (G + mu_c) * increment.curvature[i];
  std::copy(c.statev.begin(), c.statev.end(), end.internal.begin());
  for (int k = 0; k < 4; ++k)
    end.internal[i_strain + k] = stran1[k];
  end.internal[i_energy] = c.sse * inv_scale;
  end.internal[i_energy + 1] = c.spd * inv_scale;
  end.internal[i_energy + 2] = c.scd * inv_scale;
  end.internal[i_shear] = G_next;
  if (n == 6)
  {
    end.internal[i_stress_out] = c.stress[4] * inv_scale;
    end.internal[i_stress_out + 1] = c.stress[5] * inv_scale;
  }
  end.void_ratio = s.void_ratio_statev > 0
                       ? c.statev[s.void_ratio_statev - 1]
                       : material::updated_void_ratio(start.void_ratio, increment);
  end.accumulated_deviatoric_strain = start.accumulated_deviatoric_strain +
                                      material::equivalent_deviatoric_strain(increment);

  if (tangent)
  {
    Tangent& K = *tangent;
    K = Tangent{};
    // rows T11, T22, T33 and the symmetric 12 from DDSDDE; dE12 and dE21
    // both enter the engineering shear
    const unsigned int row[3] = {c11, c22, c33};
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
        K(row[i], row[j]) = D(i, j);
      K(row[i], c12) = K(row[i], c21) = D(i, 3);
    }
    for (const unsigned int r : {c12, c21})
      for (int j = 0; j < 3; ++j)
        K(r, row[j]) = D(3, j);
    K(c12, c12) = K(c21, c21) = D(3, 3) + mu_c;
    K(c12, c21) = K(c21, c12) = D(3, 3) - mu_c;
    K(material::c31, material::c31) = K(material::c32, material::c32) = l2 * (G + mu_c);
  }
  if (!material::is_finite(end) || (tangent && !material::is_finite(*tangent)))
    return fail("the UMAT's results overflowed in the host's units", 0.25);
  IntegrationResult r;
  r.n_substeps = 1;
  r.step_factor = c.pnewdt < 1e30 ? std::min(c.pnewdt, 2.0) : 1.0;
  return r;
}
} // namespace cosserat::abaqus
