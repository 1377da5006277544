// The Abaqus UEL host (abaqus_uel.h).
#include "element/abaqus_uel.h"

#include "abaqus/entry_lists.h"
#include "abaqus/umat_law.h"
#include "common/input_error.h"

#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

namespace cosserat::element
{
using namespace dealii;
using material::n_generalized;

namespace
{
/// The fields of material::State a layout name may address.
const std::vector<std::string>& state_fields()
{
  static const std::vector<std::string> names = []
  {
    std::vector<std::string> n(material::stress_component_names().begin(),
                               material::stress_component_names().end());
    n.push_back("void_ratio");
    n.push_back("accumulated_deviatoric_strain");
    return n;
  }();
  return names;
}

/// Where slot @p name of the layout lives: a State field (0..8) or an
/// internal variable (9 + its index).
struct Slot
{
  bool field;
  unsigned int index;
};

std::vector<Slot> slots(const std::vector<std::string>& layout)
{
  std::vector<Slot> s;
  unsigned int internal = 0;
  for (const auto& name : layout)
  {
    const auto& f = state_fields();
    const auto at = std::find(f.begin(), f.end(), name);
    if (at != f.end())
      s.push_back({true, static_cast<unsigned int>(at - f.begin())});
    else
      s.push_back({false, internal++});
  }
  return s;
}

double& field(material::State& st, unsigned int i)
{
  if (i < material::n_stress)
    return st.stress[i];
  if (i < n_generalized)
    return st.couple_stress[i - material::n_stress];
  return i == n_generalized ? st.void_ratio : st.accumulated_deviatoric_strain;
}

constexpr unsigned int n_nodes = 4, n_dofs = 12;
/// Abaqus node K of a Q1 cell is deal.II vertex vertex_of_node[K].
constexpr unsigned int vertex_of_node[n_nodes] = {0, 1, 3, 2};
} // namespace

void UelSettings::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Element");
  prm.declare_entry("Type", "cosserat", Patterns::Selection("cosserat|abaqus uel"),
                    "cosserat: the project's element (eqs. 5.2-5.7) with the laws of "
                    "the material sections; abaqus uel: a user element from a shared "
                    "library on every cell (docs/abaqus.md), with degree 1 in u and "
                    "omega.");
  prm.enter_subsection("Abaqus uel");
  prm.declare_entry("Library", "", Patterns::Anything(),
                    "Shared library holding the UEL, absolute or relative to the "
                    "parameter file's folder. Empty: the project's own "
                    "libcosserat_abaqus.so (its uel_ is the seed's element).");
  prm.declare_entry("Symbol", "uel_", Patterns::Anything(),
                    "Symbol of the subroutine: SUBROUTINE UEL compiled by gfortran "
                    "is 'uel_'.");
  prm.declare_entry("Element type", "1", Patterns::Integer(1),
                    "JTYPE, the n of TYPE=Un [-].");
  prm.declare_entry(
      "Properties", "1, 1, 200, 35, 10, 0.2, 0.6, 0, 0, 0, 0, 0, 0, 1, 1, 0",
      Patterns::Anything(),
      "PROPS of the UEL, one comma-separated list per material section in the "
      "problem's order (biaxial: Material normal; Material soft), separated by "
      "';'; a single list serves every material. The default drives the project's "
      "uel_ (docs/abaqus.md): law (a) from 200, 35, 10, 0.2, l = 1 mm, B-bar.");
  prm.declare_entry("Integer properties", "", Patterns::List(Patterns::Integer()),
                    "JPROPS, comma-separated.");
  prm.declare_entry(
      "State variable layout",
      "T11, T22, T33, T12, T21, M31, M32, void_ratio, accumulated_deviatoric_strain, "
      "substeps",
      Patterns::List(Patterns::Anything(), 1),
      "Names of the SVARS of one integration point (NSVARS = 4 x their number): "
      "T11, T22, T33, T12, T21, M31, M32, void_ratio and "
      "accumulated_deviatoric_strain are those fields of the point's state (initial "
      "values from the problem); other names are written as they are (initially "
      "0). The default is the layout of the project's uel_.");
  prm.leave_subsection();
  prm.leave_subsection();
}

std::shared_ptr<const UelSettings> UelSettings::parse(ParameterHandler& prm,
                                                      unsigned int n_materials,
                                                      const std::string& input_directory)
{
  prm.enter_subsection("Element");
  const bool uel = prm.get("Type") == "abaqus uel";
  prm.enter_subsection("Abaqus uel");
  auto s = std::make_shared<UelSettings>();
  const std::string where = "Element/Abaqus uel/";
  try
  {
    s->library = abaqus::library_path(prm.get("Library"), COSSERAT_ABAQUS_LIBRARY,
                                      input_directory);
    s->symbol = prm.get("Symbol");
    s->jtype = prm.get_integer("Element type");
    for (const auto& list : Utilities::split_string_list(prm.get("Properties"), ';'))
      s->props.push_back(abaqus::number_list(list, where + "Properties"));
    for (const auto& w : Utilities::split_string_list(prm.get("Integer properties")))
      s->jprops.push_back(Utilities::string_to_int(w));
    s->layout = Utilities::split_string_list(prm.get("State variable layout"));
    std::set<std::string> seen;
    for (const auto& name : s->layout)
      if (name.find_first_of(" \t") != std::string::npos || !seen.insert(name).second)
        throw_bad_entry(where + "State variable layout", name,
                        "unique names without blanks");
    if (uel)
    {
      if (s->props.size() == 1)
        s->props.resize(n_materials, s->props.front());
      if (s->props.size() != n_materials)
        throw_bad_entry(where + "Properties", prm.get("Properties"),
                        "one list, or one per material section (" +
                            std::to_string(n_materials) + ") separated by ';'");
      try
      {
        s->uel = reinterpret_cast<abaqus::UelFunction*>(
            abaqus::load_symbol(s->library, s->symbol));
      }
      catch (const std::exception& e)
      {
        throw InputError("in entry '" + where + "Library': " + e.what());
      }
    }
  }
  catch (...)
  {
    prm.leave_subsection();
    prm.leave_subsection();
    throw;
  }
  prm.leave_subsection();
  prm.leave_subsection();
  if (!uel)
    return nullptr;
  return s;
}

UelPointState::UelPointState(std::shared_ptr<const UelSettings> s, double internal_length)
    : settings(std::move(s)), l(internal_length)
{
}

material::IntegrationResult
UelPointState::integrate(const material::State& start, const material::StrainIncrement&,
                         material::State& end, material::Tangent* tangent) const noexcept
{
  end = start;
  if (tangent)
  {
    *tangent = material::Tangent{};
    for (unsigned int i = 0; i < n_generalized; ++i)
      (*tangent)(i, i) = 1.0;
  }
  material::IntegrationResult r;
  r.status = material::Status::failure;
  r.message = "a cell of an abaqus uel is integrated by the UEL, not point by point";
  r.step_factor = 0.25;
  return r;
}

std::vector<material::InternalVariable> UelPointState::internal_variables() const
{
  std::vector<material::InternalVariable> v;
  const auto s = slots(settings->layout);
  for (unsigned int i = 0; i < s.size(); ++i)
    if (!s[i].field)
      v.push_back({settings->layout[i], "-", "SVARS of the UEL at this point", 0.0});
  return v;
}

void assemble_cell_uel(const DoFHandler<2>::active_cell_iterator& cell,
                       const std::vector<double>& u, const std::vector<double>& du,
                       const UelSettings& uel,
                       const std::vector<std::shared_ptr<PointHistory>>& points,
                       CellMode mode, const CellKernelSettings& settings,
                       ScratchData& scratch, CopyData& copy)
{
  FEValues<2>& fe_values = scratch.fe_values;
  fe_values.reinit(cell);
  const FiniteElement<2>& fe = fe_values.get_fe();
  const unsigned int n = fe.n_dofs_per_cell();
  copy.reset();
  AssertThrow(n == n_dofs && points.size() == 4,
              ExcMessage("an abaqus uel needs degree 1 in u and omega"));

  // local DoF k of deal.II is DoF abaqus[k] = 3 K + c of the UEL
  std::array<unsigned int, n_dofs> abaqus_dof;
  for (unsigned int k = 0; k < n; ++k)
  {
    const auto [c, vertex] = fe.system_to_component_index(k);
    const unsigned int K =
        std::find(vertex_of_node, vertex_of_node + n_nodes, vertex) - vertex_of_node;
    abaqus_dof[k] = 3 * K + c;
  }
  const bool committed_forces = mode == CellMode::committed_forces;
  std::array<double, n_dofs> U{}, DU{}, V{}, A{}, RHS{};
  std::array<double, n_dofs * n_dofs> AMATRX{};
  for (unsigned int k = 0; k < n; ++k)
  {
    U[abaqus_dof[k]] = committed_forces ? u[k] - du[k] : u[k];
    DU[abaqus_dof[k]] = committed_forces ? 0.0 : du[k];
  }
  std::array<double, 2 * n_nodes> coords;
  for (unsigned int K = 0; K < n_nodes; ++K)
    for (unsigned int i = 0; i < 2; ++i)
      coords[i + 2 * K] = cell->vertex(vertex_of_node[K])[i];

  // SVARS at the start of the step, through the layout
  const auto layout = slots(uel.layout);
  const unsigned int per_point = layout.size();
  std::vector<double> svars(4 * per_point);
  for (unsigned int q = 0; q < 4; ++q)
  {
    material::State& st = points[q]->committed;
    for (unsigned int i = 0; i < per_point; ++i)
      svars[q * per_point + i] = layout[i].field ? field(st, layout[i].index)
                                                 : (layout[i].index < st.internal.size()
                                                        ? st.internal[layout[i].index]
                                                        : 0.0);
  }
  const std::vector<double>& props = uel.props.at(cell->material_id());
  const int ndofel = n_dofs, nrhs = 1, nsvars = svars.size(), nprops = props.size();
  const int mcrd = 2, nnode = n_nodes, kstep = 1;
  const int kinc = static_cast<int>(settings.increment);
  const int jelem = static_cast<int>(cell->global_active_cell_index() + 1);
  const int njprop = uel.jprops.size(), ndload = 0, npredf = 0, mdload = 1;
  const int request =
      mode == CellMode::newton ? abaqus::uel_residual_and_jacobian : abaqus::uel_residual;
  const int lflags[5] = {1, 0, request, 0, 0};
  const double time[2] = {settings.time, settings.time};
  const double dtime = committed_forces ? 0.0 : settings.time_increment;
  const double period = 1.0, params[3] = {0, 0, 0};
  const int jdltyp = 0, jprops_dummy = 0;
  const double adlmag = 0, ddlmag = 0, predef[2 * n_nodes] = {};
  double energy[8] = {};
  double pnewdt = std::numeric_limits<double>::max();
  const double props_dummy = 0;
  uel.uel(RHS.data(), AMATRX.data(), svars.data(), energy, &ndofel, &nrhs, &nsvars,
          props.empty() ? &props_dummy : props.data(), &nprops, coords.data(), &mcrd,
          &nnode, U.data(), DU.data(), V.data(), A.data(), &uel.jtype, time, &dtime,
          &kstep, &kinc, &jelem, params, &ndload, &jdltyp, &adlmag, predef, &npredf,
          lflags, &ndofel, &ddlmag, &mdload, &pnewdt,
          uel.jprops.empty() ? &jprops_dummy : uel.jprops.data(), &njprop, &period);

  auto finite = [](const double* x, std::size_t m)
  { return std::all_of(x, x + m, [](double v) { return std::isfinite(v); }); };
  const bool ok = finite(RHS.data(), RHS.size()) && finite(svars.data(), svars.size()) &&
                  (request != abaqus::uel_residual_and_jacobian ||
                   finite(AMATRX.data(), AMATRX.size())) &&
                  !std::isnan(pnewdt);
  if (!ok || pnewdt < 1.0)
  {
    const Point<2> centre = cell->center();
    copy.status.add_failure(
        ok ? std::max(pnewdt, 0.01) : 0.25,
        ok ? "the UEL asked for a smaller increment (PNEWDT < 1)"
           : "the UEL returned a non-finite RHS, AMATRX, SVARS or PNEWDT",
        jelem, {{centre[0], centre[1]}});
    RHS.fill(0.0);
    AMATRX.fill(0.0);
    for (unsigned int a = 0; a < n_dofs; ++a)
      AMATRX[a + a * n_dofs] = 1.0;
  }
  for (unsigned int k = 0; k < n; ++k)
  {
    copy.rhs(k) = RHS[abaqus_dof[k]];
    copy.internal(k) = -RHS[abaqus_dof[k]];
    if (mode == CellMode::newton)
      for (unsigned int l = 0; l < n; ++l)
        copy.matrix(k, l) = AMATRX[abaqus_dof[k] + abaqus_dof[l] * n_dofs];
  }
  if (committed_forces)
    return;
  // the returned SVARS are the trial states (on failure the start states)
  for (unsigned int q = 0; q < 4; ++q)
  {
    material::State& st = points[q]->trial;
    st = points[q]->committed;
    if (!copy.status.ok())
      continue;
    for (unsigned int i = 0; i < per_point; ++i)
    {
      const double x = svars[q * per_point + i];
      if (layout[i].field)
        field(st, layout[i].index) = x;
      else if (layout[i].index < st.internal.size())
        st.internal[layout[i].index] = x;
    }
  }
  // the path measure from the host's kinematics, as for the native element
  if (settings.bbar)
    mean_gradients(fe_values, scratch.mean_grad);
  for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q)
  {
    strain_matrix(fe_values, q, scratch.mean_grad, settings.bbar, scratch.B);
    add_path_measure(scratch.B, strain_increment(scratch.B, du), fe_values.JxW(q),
                     mode == CellMode::newton, copy);
  }
}
} // namespace cosserat::element
