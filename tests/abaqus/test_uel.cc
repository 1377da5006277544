// The exported uel_ of libcosserat_abaqus.so (its own shape functions,
// B-bar and DoF order) against the native cell kernel of deal.II, called
// directly and through the UEL host (element/abaqus_uel.h), on a distorted
// cell: RHS, AMATRX and the updated states.
#include "abaqus/abi.h"
#include "element/abaqus_uel.h"
#include "element/cell_kernel.h"
#include "material/calibration.h"
#include "material/elastic_law.h"
#include "material/hypoplastic_law.h"
#include "tests/testing/random_states.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <memory>
#include <random>

using namespace cosserat;
using namespace dealii;

namespace
{
const std::string exported = COSSERAT_ABAQUS_LIBRARY;

struct Cell
{
  Triangulation<2> tria;
  FESystem<2> fe{FE_Q<2>(1), 2, FE_Q<2>(1), 1};
  DoFHandler<2> dofs;
  Cell()
  {
    // deal.II's vertex order (lexicographic); a distorted quadrilateral
    GridGenerator::general_cell(tria, {Point<2>(0.1, -0.2), Point<2>(2.1, 0.2),
                                       Point<2>(0.3, 1.7), Point<2>(2.4, 2.2)});
    dofs.reinit(tria);
    dofs.distribute_dofs(fe);
  }
};

/// Abaqus' DoF 3 K + c of deal.II's local DoF k: node K of vertex v is
/// counterclockwise (vertices 0, 1, 3, 2).
std::vector<unsigned int> abaqus_order(const FiniteElement<2>& fe)
{
  const unsigned int node_of_vertex[4] = {0, 1, 3, 2};
  std::vector<unsigned int> a(fe.n_dofs_per_cell());
  for (unsigned int k = 0; k < a.size(); ++k)
  {
    const auto [c, v] = fe.system_to_component_index(k);
    a[k] = 3 * node_of_vertex[v] + c;
  }
  return a;
}

struct Case
{
  std::shared_ptr<const material::MaterialLaw> law;
  std::vector<double> props;
  bool bbar;
};

std::vector<Case> cases()
{
  const double l = 0.8;
  const auto c = material::calibrate(material::TriaxialQuantities{});
  material::ElasticConstants e;
  std::vector<Case> v;
  for (bool bbar : {true, false})
  {
    v.push_back({std::make_shared<material::MicropolarHypoplasticLaw>(c, l),
                 {1, 1, 200, 35, 10, 0.2, 0.6, 0, 0, 0, 0, 0, 0, l, bbar ? 1.0 : 0.0, 0},
                 bbar});
    v.push_back(
        {std::make_shared<material::MicropolarElasticLaw>(e, l),
         {4, 0, e.lambda, e.mu, e.mu_c, 0, 0.6, 0, 0, 0, 0, 0, 0, l, bbar ? 1.0 : 0.0, 0},
         bbar});
  }
  return v;
}

std::vector<std::shared_ptr<element::PointHistory>> random_points(std::mt19937& rng,
                                                                  double l)
{
  std::vector<std::shared_ptr<element::PointHistory>> p;
  for (int q = 0; q < 4; ++q)
  {
    auto h = std::make_shared<element::PointHistory>();
    h->committed = cosserat::testing::random_state(rng, l);
    h->trial = h->committed;
    p.push_back(h);
  }
  return p;
}
} // namespace

TEST(ExportedUel, EqualsTheNativeElementOnADistortedCell)
{
  void* lib = dlopen(exported.c_str(), RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(lib, nullptr) << dlerror();
  auto* uel = reinterpret_cast<abaqus::UelFunction*>(dlsym(lib, "uel_"));
  ASSERT_NE(uel, nullptr);
  Cell cell;
  const auto order = abaqus_order(cell.fe);
  const QGauss<2> quadrature(2);
  const QGauss<1> face_quadrature(2);
  element::ScratchData scratch(cell.fe, quadrature, face_quadrature);
  std::mt19937 rng(17);
  for (const auto& c : cases())
  {
    SCOPED_TRACE(c.law->name() + (c.bbar ? " with B-bar" : " without B-bar"));
    const auto points = random_points(rng, c.law->internal_length());
    std::vector<double> du(12);
    std::normal_distribution<double> n(0.0, 1e-3);
    for (double& x : du)
      x = n(rng);
    element::CellKernelSettings settings;
    settings.bbar = c.bbar;
    settings.freeze_substeps = false;
    element::CopyData native(12);
    const auto it = cell.dofs.begin_active();
    element::assemble_cell(it, du, *c.law, points, element::CellMode::newton, settings,
                           scratch, native);
    ASSERT_TRUE(native.status.ok());

    // the same through uel_, as Abaqus calls it
    std::vector<double> svars(40), U(12), DU(12), V(12), A(12), RHS(12), K(144);
    for (int q = 0; q < 4; ++q)
    {
      const auto y = points[q]->committed.generalized();
      std::copy(y.begin(), y.end(), svars.begin() + 10 * q);
      svars[10 * q + 7] = points[q]->committed.void_ratio;
    }
    for (unsigned int k = 0; k < 12; ++k)
      DU[order[k]] = U[order[k]] = du[k];
    double coords[8];
    const unsigned int vertex_of_node[4] = {0, 1, 3, 2};
    for (int K = 0; K < 4; ++K)
      for (int i = 0; i < 2; ++i)
        coords[i + 2 * K] = it->vertex(vertex_of_node[K])[i];
    const int ndofel = 12, nrhs = 1, nsvars = 40, nprops = c.props.size(), mcrd = 2,
              nnode = 4, jtype = 1, kstep = 1, kinc = 1, jelem = 1, zero = 0, one = 1;
    const int lflags[5] = {1, 0, 1, 0, 0};
    const double time[2] = {0, 0}, dtime = 1, params[3] = {}, period = 1, dummy = 0;
    double energy[8] = {}, pnewdt = 1e30;
    uel(RHS.data(), K.data(), svars.data(), energy, &ndofel, &nrhs, &nsvars,
        c.props.data(), &nprops, coords, &mcrd, &nnode, U.data(), DU.data(), V.data(),
        A.data(), &jtype, time, &dtime, &kstep, &kinc, &jelem, params, &zero, &zero,
        &dummy, &dummy, &zero, lflags, &ndofel, &dummy, &one, &pnewdt, &zero, &zero,
        &period);
    EXPECT_GT(pnewdt, 0.99);

    // and through the host
    element::UelSettings host;
    host.library = exported;
    host.uel = uel;
    host.props = {c.props};
    host.layout = {"T11",     "T22",        "T33",
                   "T12",     "T21",        "M31",
                   "M32",     "void_ratio", "accumulated_deviatoric_strain",
                   "substeps"};
    element::UelPointState layout_law(std::make_shared<element::UelSettings>(host),
                                      c.law->internal_length());
    auto hosted = random_points(rng, 1.0);
    for (int q = 0; q < 4; ++q)
    {
      hosted[q]->committed = points[q]->committed;
      layout_law.initialize_state(hosted[q]->committed);
      hosted[q]->committed.accumulated_deviatoric_strain = 0;
    }
    std::vector<double> u(du);
    element::CopyData via_host(12);
    element::assemble_cell_uel(it, u, du, host, hosted, element::CellMode::newton,
                               settings, scratch, via_host);
    ASSERT_TRUE(via_host.status.ok()) << via_host.status.message;

    double scale_r = 0, scale_k = 0;
    for (unsigned int k = 0; k < 12; ++k)
    {
      scale_r = std::max(scale_r, std::abs(native.rhs(k)));
      for (unsigned int l = 0; l < 12; ++l)
        scale_k = std::max(scale_k, std::abs(native.matrix(k, l)));
    }
    for (unsigned int k = 0; k < 12; ++k)
    {
      EXPECT_NEAR(RHS[order[k]], native.rhs(k), 1e-12 * scale_r) << k;
      EXPECT_NEAR(via_host.rhs(k), native.rhs(k), 1e-12 * scale_r) << k;
      EXPECT_NEAR(via_host.internal(k), native.internal(k), 1e-12 * scale_r) << k;
      for (unsigned int l = 0; l < 12; ++l)
      {
        // AMATRX is column-major: AMATRX(a, b) at a + 12 b
        EXPECT_NEAR(K[order[k] + 12 * order[l]], native.matrix(k, l), 1e-12 * scale_k)
            << k << " " << l;
        EXPECT_NEAR(via_host.matrix(k, l), native.matrix(k, l), 1e-12 * scale_k);
      }
    }
    for (int q = 0; q < 4; ++q)
    {
      const auto y = points[q]->trial.generalized();
      const auto h = hosted[q]->trial.generalized();
      for (unsigned int i = 0; i < material::n_generalized; ++i)
      {
        EXPECT_NEAR(svars[10 * q + i], y[i], 1e-12 * (1 + std::abs(y[i])));
        EXPECT_NEAR(h[i], y[i], 1e-12 * (1 + std::abs(y[i])));
      }
      EXPECT_NEAR(hosted[q]->trial.void_ratio, points[q]->trial.void_ratio, 1e-14);
    }
    // the path measure of the host's kinematics is the native one
    ASSERT_EQ(via_host.path_terms.size(), native.path_terms.size());
    for (std::size_t q = 0; q < native.path_terms.size(); ++q)
      EXPECT_DOUBLE_EQ(via_host.path_terms[q], native.path_terms[q]);
  }
}

TEST(ExportedUel, RefusesWhatItIsNotWithPnewdt)
{
  void* lib = dlopen(exported.c_str(), RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(lib, nullptr);
  auto* uel = reinterpret_cast<abaqus::UelFunction*>(dlsym(lib, "uel_"));
  std::vector<double> svars(40), U(12), RHS(12), K(144), props = {1, 1, 200, 35, 10, 0.2};
  const double coords[8] = {0, 0, 1, 0, 1, 1, 0, 1};
  const int ndofel = 12, nrhs = 1, nprops = props.size(), mcrd = 2, nnode = 4, jtype = 1,
            kstep = 1, kinc = 1, jelem = 5, zero = 0, one = 1;
  const int lflags[5] = {1, 0, 1, 0, 0};
  const double time[2] = {0, 0}, dtime = 1, params[3] = {}, period = 1, dummy = 0;
  double energy[8] = {};
  for (const int nsvars : {40, 20})
  {
    // too few SVARS, or a zero initial stress (no compressive state)
    double pnewdt = 1e30;
    uel(RHS.data(), K.data(), svars.data(), energy, &ndofel, &nrhs, &nsvars, props.data(),
        &nprops, coords, &mcrd, &nnode, U.data(), U.data(), U.data(), U.data(), &jtype,
        time, &dtime, &kstep, &kinc, &jelem, params, &zero, &zero, &dummy, &dummy, &zero,
        lflags, &ndofel, &dummy, &one, &pnewdt, &zero, &zero, &period);
    EXPECT_LE(pnewdt, 0.25) << nsvars;
  }
}
