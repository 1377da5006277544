#pragma once
/**
 * @file
 * The Abaqus UEL host: `set Type = abaqus uel` in subsection Element runs a
 * user element from a shared library on every cell, in place of the cell
 * kernel of eq. 5.2 (docs/abaqus.md maps every argument).
 *
 * Per call the UEL receives the cell as a four-node element with degrees of
 * freedom (u1, u2, omega3) at every node (Abaqus' 1, 2, 6), nodes
 * counterclockwise from the cell's first vertex (deal.II vertices 0, 1, 3,
 * 2), U (at the trial iterate) and DU (since the start of the load step),
 * its SVARS at the start of the step, PROPS of the cell's material, JPROPS,
 * the pseudo time (TIME = load factor, DTIME its trial increment), KINC
 * (the step) and JELEM (the cell's global number + 1). RHS (= -internal
 * force) and AMATRX (= d internal force / dU) are assembled with deal.II's
 * constraints like the native kernel's; the host adds the pressure loads
 * and computes the path measure from its own kinematics.
 *
 * The SVARS live in the quadrature-point history, so checkpoints, VTU
 * fields and restarts carry them: slice q of NSVARS/4 values belongs to the
 * 2x2 Gauss point q (lexicographic, as Abaqus numbers the points of a CPE4)
 * and is read through a layout of names: T11, T22, T33, T12, T21, M31, M32,
 * void_ratio and accumulated_deviatoric_strain go to those fields of the
 * point's state (so stresses are written and problems measure them), any
 * other name is an internal variable of that name. A failure (PNEWDT < 1,
 * or a non-finite RHS, AMATRX or SVARS) is reported like a material point's,
 * naming the element.
 */

#include "abaqus/abi.h"
#include "element/cell_kernel.h"
#include "element/point_history.h"
#include "material/material_point.h"

#include <deal.II/base/parameter_handler.h>

#include <memory>
#include <string>
#include <vector>

namespace cosserat::element
{
/// The user element and its data.
struct UelSettings
{
  std::string library;
  std::string symbol = "uel_";
  int jtype = 1;                          ///< JTYPE (TYPE=U1)
  std::vector<std::vector<double>> props; ///< PROPS per material id
  std::vector<int> jprops;                ///< JPROPS
  std::vector<std::string> layout;        ///< names of one point's SVARS
  abaqus::UelFunction* uel = nullptr;

  /// NSVARS = 4 x the layout.
  unsigned int n_svars() const { return 4 * layout.size(); }
  /// Declare subsection "Element" (Type, subsection "Abaqus uel").
  static void declare_parameters(dealii::ParameterHandler& prm);
  /// Parse subsection Element; null for Type = cosserat. @p n_materials is
  /// the number of material sections, @p input_directory the parameter
  /// file's folder for a relative Library. Throws InputError naming the
  /// entry.
  static std::shared_ptr<const UelSettings> parse(dealii::ParameterHandler& prm,
                                                  unsigned int n_materials,
                                                  const std::string& input_directory);
};

/**
 * The quadrature-point state of a UEL cell as a material law for the
 * hosts' history, output and checkpoints: its internal variables are the
 * layout's names that are not fields of material::State. It is never
 * integrated (integrate() refuses); the UEL integrates the element.
 */
class UelPointState : public material::MaterialLaw
{
public:
  UelPointState(std::shared_ptr<const UelSettings> settings, double internal_length);
  material::IntegrationResult
  integrate(const material::State& start, const material::StrainIncrement& increment,
            material::State& end, material::Tangent* tangent) const noexcept override;
  std::string name() const override { return "abaqus uel"; }
  double internal_length() const override { return l; }
  std::vector<material::InternalVariable> internal_variables() const override;

private:
  std::shared_ptr<const UelSettings> settings;
  double l;
};

/**
 * The UEL's contribution of @p cell (Q1 in u1, u2, omega) for the trial
 * values @p u and the increments @p du of its local DoFs (deal.II order),
 * like assemble_cell(): copy.matrix, copy.rhs, copy.internal, the path
 * terms and their gradient; the trial states of @p points from the
 * returned SVARS (not in committed_forces mode, which calls the UEL with
 * DU = 0 for the residual only).
 */
void assemble_cell_uel(const dealii::DoFHandler<2>::active_cell_iterator& cell,
                       const std::vector<double>& u, const std::vector<double>& du,
                       const UelSettings& uel,
                       const std::vector<std::shared_ptr<PointHistory>>& points,
                       CellMode mode, const CellKernelSettings& settings,
                       ScratchData& scratch, CopyData& copy);
} // namespace cosserat::element
