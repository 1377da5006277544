#pragma once
/**
 * @file
 * The components of the finite-element field: the FESystem (u1, u2, omega)
 * of the solver (element/generalized_strain.h), the components the problems
 * prescribe and tie.
 */

namespace cosserat::element
{
/// Field components of the FE system.
enum FieldComponent : unsigned int
{
  u1 = 0,
  u2 = 1,
  omega = 2
};
} // namespace cosserat::element
