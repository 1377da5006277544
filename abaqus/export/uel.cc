// The exported uel_ of libcosserat_abaqus.so: the seed's four-node
// Cosserat element (eqs. 5.2-5.7) with the project's micropolar laws, for
// *USER ELEMENT, TYPE=U1, NODES=4, COORDINATES=2, VARIABLES=40 with degrees
// of freedom 1, 2, 6 at every node (u1, u2, omega3).
//
// Nodes counterclockwise as in Abaqus' CPE4; 2x2 Gauss points in the order
// (-,-), (+,-), (-,+), (+,+); the generalized strain of eq. 5.5 with
// E12 = u1,2 + omega, E21 = u2,1 - omega and k = grad omega (in 1/length:
// the seed's l N,i rows scale m by 1/l, which gives the same equations),
// the in-plane volumetric part of E11, E22 from the element means of the
// shape-function gradients when B-bar is on (eqs. 5.6-5.7).
// RHS = -(internal forces) (no distributed loads), AMATRX = d(internal
// forces)/dU with the law's consistent tangent.
//
// PROPS: abaqus/export/law_from_props.h. SVARS, 10 per integration point
// (NSVARS >= 40): T11, T22, T33, T12, T21, M31, M32, void ratio e,
// accumulated equivalent deviatoric strain, substeps of the last increment.
// A point whose 10 SVARS are all zero starts from the isotropic stress
// PROPS(16) and e = PROPS(7). A refused increment sets PNEWDT < 1 and
// leaves the SVARS of that point as they came.
#include "abaqus/abi.h"
#include "abaqus/export/law_from_props.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace
{
using namespace cosserat;
using material::n_generalized;

constexpr int n_nodes = 4, n_dofs = 12, n_points = 4, svars_per_point = 10;

/// Shape functions and their gradients at the 2x2 Gauss points of a
/// bilinear quadrilateral with nodes @p x (x[K] = (x1, x2)).
struct Q1Geometry
{
  std::array<std::array<double, n_nodes>, n_points> N;
  std::array<std::array<std::array<double, 2>, n_nodes>, n_points> dN; // d/dx
  std::array<double, n_points> JxW;
  std::array<std::array<double, 2>, n_points> x;
  std::array<std::array<double, 2>, n_nodes> mean_dN; // eq. 5.7
  bool ok = true;
};

Q1Geometry geometry(const double* coords, int mcrd)
{
  static const double xi_K[n_nodes] = {-1, 1, 1, -1}, eta_K[n_nodes] = {-1, -1, 1, 1};
  const double g = 1.0 / std::sqrt(3.0);
  static const double xi_q[n_points] = {-1, 1, -1, 1}, eta_q[n_points] = {-1, -1, 1, 1};
  Q1Geometry G;
  double volume = 0;
  for (auto& m : G.mean_dN)
    m = {0, 0};
  for (int q = 0; q < n_points; ++q)
  {
    const double xi = g * xi_q[q], eta = g * eta_q[q];
    double J[2][2] = {{0, 0}, {0, 0}}; // J[i][a] = dx_i/dxi_a
    std::array<std::array<double, 2>, n_nodes> dNr;
    G.x[q] = {0, 0};
    for (int K = 0; K < n_nodes; ++K)
    {
      G.N[q][K] = 0.25 * (1 + xi * xi_K[K]) * (1 + eta * eta_K[K]);
      dNr[K] = {0.25 * xi_K[K] * (1 + eta * eta_K[K]),
                0.25 * eta_K[K] * (1 + xi * xi_K[K])};
      for (int i = 0; i < 2; ++i)
      {
        const double xK = coords[i + K * mcrd];
        G.x[q][i] += G.N[q][K] * xK;
        for (int a = 0; a < 2; ++a)
          J[i][a] += xK * dNr[K][a];
      }
    }
    const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (!(det > 0))
      G.ok = false;
    // grad_x N = J^-T grad_xi N
    const double inv[2][2] = {{J[1][1] / det, -J[0][1] / det},
                              {-J[1][0] / det, J[0][0] / det}}; // inv[a][i] = dxi_a/dx_i
    for (int K = 0; K < n_nodes; ++K)
      for (int i = 0; i < 2; ++i)
        G.dN[q][K][i] = dNr[K][0] * inv[0][i] + dNr[K][1] * inv[1][i];
    G.JxW[q] = det;
    volume += det;
    for (int K = 0; K < n_nodes; ++K)
      for (int i = 0; i < 2; ++i)
        G.mean_dN[K][i] += det * G.dN[q][K][i];
  }
  for (auto& m : G.mean_dN)
    for (double& v : m)
      v /= volume;
  return G;
}

/// The generalized strain of a unit value of DoF k = 3 K + c at point q.
using StrainRows = std::array<std::array<double, n_generalized>, n_dofs>;

StrainRows strain_matrix(const Q1Geometry& G, int q, bool bbar)
{
  using namespace material;
  StrainRows B{};
  for (int K = 0; K < n_nodes; ++K)
  {
    const auto& d = G.dN[q][K];
    const auto& m = G.mean_dN[K];
    auto& u1 = B[3 * K];
    auto& u2 = B[3 * K + 1];
    auto& w = B[3 * K + 2];
    u1[c11] = bbar ? 0.5 * (m[0] + d[0]) : d[0];
    u1[c22] = bbar ? 0.5 * (m[0] - d[0]) : 0.0;
    u1[c12] = d[1];
    u2[c11] = bbar ? 0.5 * (m[1] - d[1]) : 0.0;
    u2[c22] = bbar ? 0.5 * (m[1] + d[1]) : d[1];
    u2[c21] = d[0];
    w[c12] = G.N[q][K];
    w[c21] = -G.N[q][K];
    w[c31] = d[0];
    w[c32] = d[1];
  }
  return B;
}
} // namespace

extern "C" __attribute__((visibility("default"))) void
uel_(double* rhs, double* amatrx, double* svars, double* /*energy*/, const int* ndofel,
     const int* nrhs, const int* nsvars, const double* props, const int* nprops,
     const double* coords, const int* mcrd, const int* nnode, const double* /*u*/,
     const double* du, const double* /*v*/, const double* /*a*/, const int* /*jtype*/,
     const double* /*time*/, const double* /*dtime*/, const int* /*kstep*/,
     const int* /*kinc*/, const int* jelem, const double* /*params*/,
     const int* /*ndload*/, const int* /*jdltyp*/, const double* /*adlmag*/,
     const double* /*predef*/, const int* /*npredf*/, const int* lflags,
     const int* mlvarx, const double* /*ddlmag*/, const int* /*mdload*/, double* pnewdt,
     const int* /*jprops*/, const int* /*njprop*/, const double* /*period*/)
{
  const int n = *ndofel, ld = *mlvarx;
  for (int r = 0; r < *nrhs; ++r)
    std::fill(rhs + r * ld, rhs + r * ld + n, 0.0);
  std::fill(amatrx, amatrx + n * n, 0.0);
  auto refuse = [&](const std::string& why)
  {
    abaqus::report_once("uel_ at element " + std::to_string(*jelem) + ": " + why +
                        " (PNEWDT = 0.25)");
    *pnewdt = std::min(*pnewdt, 0.25);
  };
  const int request = lflags[2];
  if (request != abaqus::uel_residual_and_jacobian && request != abaqus::uel_jacobian &&
      request != abaqus::uel_residual)
    return; // mass, damping, perturbation: none in a static Cosserat element
  if (*nnode != n_nodes || n != n_dofs || *mcrd < 2)
    return refuse("NNODE = " + std::to_string(*nnode) + ", NDOFEL = " +
                  std::to_string(n) + ", MCRD = " + std::to_string(*mcrd) +
                  ": the element has 4 nodes with degrees of freedom 1, 2, 6 and 2 "
                  "coordinates");
  if (*nsvars < n_points * svars_per_point)
    return refuse("NSVARS = " + std::to_string(*nsvars) + ": VARIABLES=40 are needed");
  const abaqus::PropsLaw& entry = abaqus::law_from_props(props, *nprops, true);
  if (!entry.law)
    return refuse(entry.error);
  const Q1Geometry G = geometry(coords, *mcrd);
  if (!G.ok)
    return refuse("the element is inverted or degenerate (det J <= 0)");

  const bool update = request != abaqus::uel_jacobian;
  const bool with_matrix = request != abaqus::uel_residual;
  for (int q = 0; q < n_points; ++q)
  {
    const StrainRows B = strain_matrix(G, q, entry.bbar);
    material::StrainIncrement dE;
    for (int k = 0; k < n_dofs; ++k)
      if (du[k] != 0.0)
        for (unsigned int i = 0; i < n_generalized; ++i)
          dE[i] += B[k][i] * du[k];
    double* sv = svars + q * svars_per_point;
    material::State start;
    if (std::all_of(sv, sv + svars_per_point, [](double x) { return x == 0.0; }))
    {
      const double s0 = entry.initial_stress;
      start.stress = {s0, s0, s0, 0, 0};
      start.void_ratio = entry.e0;
    }
    else
    {
      start.stress = {sv[0], sv[1], sv[2], sv[3], sv[4]};
      start.couple_stress = {sv[5], sv[6]};
      start.void_ratio = sv[7];
      start.accumulated_deviatoric_strain = sv[8];
    }
    entry.law->initialize_state(start);
    material::State end;
    material::Tangent K;
    const auto r = entry.law->integrate(start, dE, end, with_matrix ? &K : nullptr);
    if (!r.ok())
    {
      *pnewdt = std::min(*pnewdt, r.step_factor);
      end = start;
    }
    else if (update)
    {
      const auto y = end.generalized();
      std::copy(y.begin(), y.end(), sv);
      sv[7] = end.void_ratio;
      sv[8] = end.accumulated_deviatoric_strain;
      sv[9] = r.n_substeps;
    }
    const auto sigma = end.generalized();
    const double w = G.JxW[q];
    for (int k = 0; k < n_dofs; ++k)
    {
      double s = 0;
      for (unsigned int i = 0; i < n_generalized; ++i)
        s += B[k][i] * sigma[i];
      rhs[k] -= s * w;
    }
    if (!with_matrix)
      continue;
    std::array<std::array<double, n_generalized>, n_dofs> KB;
    for (int l = 0; l < n_dofs; ++l)
      for (unsigned int i = 0; i < n_generalized; ++i)
      {
        double s = 0;
        for (unsigned int j = 0; j < n_generalized; ++j)
          s += K(i, j) * B[l][j];
        KB[l][i] = s;
      }
    for (int k = 0; k < n_dofs; ++k)
      for (int l = 0; l < n_dofs; ++l)
      {
        double s = 0;
        for (unsigned int i = 0; i < n_generalized; ++i)
          s += B[k][i] * KB[l][i];
        amatrx[k + l * n] += s * w; // column-major AMATRX(k, l)
      }
  }
}
