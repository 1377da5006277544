// The exported umat_ of libcosserat_abaqus.so: the project's hypoplastic
// laws without couple stresses (eq. 3.27 = the non-polar limit of
// eq. 4.28, with and without the void ratio, and Wu's eq. 3.24) for an
// Abaqus plane-strain element (NDI = 3, NSHR = 1) or a 6-component host
// with zero 13, 23 strains. PROPS: abaqus/export/law_from_props.h. STATEV
// (those beyond NSTATV are not written):
//   1 void ratio e (PROPS(7) while STATEV(1) = 0), 2 substeps of the last
//   increment, 3 its status (0 success, 1 accuracy not checked, 2 refused),
//   4 accumulated equivalent deviatoric strain, 5 estimated relative error.
// DDSDDE is the exact derivative of the discrete update (the symmetric
// stress against the symmetric strain, engineering shear); a refused
// increment returns PNEWDT < 1 and the stress as it came.
#include "abaqus/abi.h"
#include "abaqus/export/law_from_props.h"

#include <algorithm>
#include <cmath>

namespace
{
using namespace cosserat;
using material::c11;
using material::c12;
using material::c21;
using material::c22;
using material::c33;

/// Columns of the symmetric strain (11, 22, 33, engineering 12) as
/// combinations of the generalized components, and the rows of the
/// symmetric stress: 12 is the mean of 12 and 21 for both.
void symmetric_tangent(const material::Tangent& K, int ntens, double* ddsdde)
{
  const unsigned int normal[3] = {c11, c22, c33};
  auto row = [&](int a, unsigned int j)
  { return a < 3 ? K(normal[a], j) : 0.5 * (K(c12, j) + K(c21, j)); };
  std::fill(ddsdde, ddsdde + ntens * ntens, 0.0);
  for (int a = 0; a < 4; ++a)
  {
    for (int b = 0; b < 3; ++b)
      ddsdde[a + b * ntens] = row(a, normal[b]);
    ddsdde[a + 3 * ntens] = 0.5 * (row(a, c12) + row(a, c21));
  }
  // 13 and 23 of a 6-component host: the 12 shear stiffness, so that its
  // system stays regular (the plane-strain law has no such strains)
  for (int a = 4; a < ntens; ++a)
    ddsdde[a + a * ntens] = ddsdde[3 + 3 * ntens];
}

void isotropic_fallback(const double* stress, int ntens, double* ddsdde)
{
  double p = 0;
  for (int i = 0; i < 3; ++i)
    p += std::abs(stress[i]) / 3.0;
  std::fill(ddsdde, ddsdde + ntens * ntens, 0.0);
  for (int i = 0; i < ntens; ++i)
    ddsdde[i + i * ntens] = 100.0 * std::max(p, 1.0);
}
} // namespace

extern "C" __attribute__((visibility("default"))) void
umat_(double* stress, double* statev, double* ddsdde, double* /*sse*/, double* /*spd*/,
      double* /*scd*/, double* /*rpl*/, double* /*ddsddt*/, double* /*drplde*/,
      double* /*drpldt*/, const double* /*stran*/, const double* dstran,
      const double* /*time*/, const double* /*dtime*/, const double* /*temp*/,
      const double* /*dtemp*/, const double* /*predef*/, const double* /*dpred*/,
      const char* /*cmname*/, const int* ndi, const int* nshr, const int* ntens,
      const int* nstatv, const double* props, const int* nprops, const double* /*coords*/,
      const double* /*drot*/, double* pnewdt, const double* /*celent*/,
      const double* /*dfgrd0*/, const double* /*dfgrd1*/, const int* noel, const int* npt,
      const int* /*layer*/, const int* /*kspt*/, const int* /*jstep*/,
      const int* /*kinc*/, abaqus::FortranLength /*cmname_len*/)
{
  const int n = *ntens;
  auto refuse = [&](const std::string& why)
  {
    abaqus::report_once("umat_ at element " + std::to_string(*noel) + ", point " +
                        std::to_string(*npt) + ": " + why +
                        " (the increment is refused with PNEWDT = 0.25)");
    isotropic_fallback(stress, n, ddsdde);
    *pnewdt = std::min(*pnewdt, 0.25);
    if (*nstatv >= 3)
      statev[2] = 2;
  };
  if (*ndi != 3 || (*nshr != 1 && *nshr != 3) || n != *ndi + *nshr)
    return refuse("NDI = " + std::to_string(*ndi) + ", NSHR = " + std::to_string(*nshr) +
                  ": only plane strain (NDI = 3, NSHR = 1) or NDI = 3, NSHR = 3 with "
                  "zero 13 and 23 strains");
  if (n == 6 && (dstran[4] != 0 || dstran[5] != 0))
    return refuse("non-zero strains 13 or 23: the law is plane strain");
  const abaqus::PropsLaw& entry = abaqus::law_from_props(props, *nprops, false);
  if (!entry.law)
    return refuse(entry.error);
  if (*nstatv < 1 && std::lround(props[0]) == 2)
    return refuse("law 2 (with the void ratio) needs NSTATV >= 1 for e");
  const bool with_e = *nstatv >= 1 && statev[0] != 0;

  material::State start;
  start.stress = {stress[0], stress[1], stress[2], stress[3], stress[3]};
  start.void_ratio = with_e ? statev[0] : entry.e0;
  start.accumulated_deviatoric_strain = *nstatv >= 4 ? statev[3] : 0.0;
  material::StrainIncrement d;
  d.strain = {dstran[0], dstran[1], dstran[2], 0.5 * dstran[3], 0.5 * dstran[3]};
  material::State end;
  material::Tangent K;
  const auto r = entry.law->integrate(start, d, end, &K);
  symmetric_tangent(K, n, ddsdde);
  if (!r.ok())
  {
    *pnewdt = std::min(*pnewdt, r.step_factor);
    if (*nstatv >= 3)
      statev[2] = 2;
    return;
  }
  stress[0] = end.stress[c11];
  stress[1] = end.stress[c22];
  stress[2] = end.stress[c33];
  stress[3] = 0.5 * (end.stress[c12] + end.stress[c21]);
  const double report[5] = {end.void_ratio, double(r.n_substeps),
                            r.status == material::Status::success ? 0.0 : 1.0,
                            end.accumulated_deviatoric_strain, r.error_estimate};
  for (int i = 0; i < std::min(*nstatv, 5); ++i)
    statev[i] = report[i];
  // an accepted increment never asks for a cutback (PNEWDT < 1 would make
  // Abaqus abandon it); a factor above 1 suggests a larger next increment
  *pnewdt = std::min(*pnewdt, std::max(r.step_factor, 1.0));
}
