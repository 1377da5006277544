#pragma once
/**
 * @file
 * Cosserat kinematics of one cell: the generalized strain of eq. 5.5,
 * optionally with the selective reduced integration of eq. 5.6 (B-bar).
 *
 * The FE space is an FESystem with components (u1, u2, omega). For local
 * shape function k with component c, b_k(q) is the generalized strain
 * (E11, E22, E33, E12, E21, k1, k2) of a unit value of that DoF at
 * quadrature point q:
 *   c = u1:    E11 = N,1   E12 = N,2
 *   c = u2:    E22 = N,2   E21 = N,1
 *   c = omega: E12 = N     E21 = -N     k1 = N,1   k2 = N,2
 * With B-bar (eq. 5.6) the in-plane volumetric part of E11, E22 uses the
 * cell mean of the gradients (eq. 5.7):
 *   E11 = N,1 + (mean(N,i) - N,i)_vol / 2 ...  i.e.
 *   u1: E11 = (N̄,1 + N,1)/2, E22 = (N̄,1 - N,1)/2
 *   u2: E11 = (N̄,2 - N,2)/2, E22 = (N̄,2 + N,2)/2.
 * The curvature is k = grad(omega), in 1/mm: the couple stress and l enter
 * through the material law, not through B (the seed's l N,i rows scale m).
 */

#include "material/material_point.h"

#include <deal.II/base/tensor.h>
#include <deal.II/fe/fe_values.h>

#include <array>
#include <vector>

namespace cosserat::element
{
/// Generalized strain of a unit DoF value: one entry per local DoF.
using StrainMatrix = std::vector<std::array<double, material::n_generalized>>;

/// Cell means of the shape-function gradients (eq. 5.7), one per local DoF.
void mean_gradients(const dealii::FEValues<2>& fe_values,
                    std::vector<dealii::Tensor<1, 2>>& mean_grad);

/// Fill @p B (size dofs_per_cell) at quadrature point @p q.
void strain_matrix(const dealii::FEValues<2>& fe_values, unsigned int q,
                   const std::vector<dealii::Tensor<1, 2>>& mean_grad, bool use_bbar,
                   StrainMatrix& B);

/// Generalized strain increment at a point from local DoF increments.
material::StrainIncrement strain_increment(const StrainMatrix& B,
                                           const std::vector<double>& local_increment);
} // namespace cosserat::element
