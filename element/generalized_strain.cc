#include "element/generalized_strain.h"

namespace cosserat::element
{
using namespace material;

void mean_gradients(const dealii::FEValues<2>& fe_values,
                    std::vector<dealii::Tensor<1, 2>>& mean_grad)
{
  const unsigned int n = fe_values.dofs_per_cell;
  mean_grad.assign(n, dealii::Tensor<1, 2>());
  double volume = 0;
  for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q)
  {
    const double w = fe_values.JxW(q);
    volume += w;
    for (unsigned int k = 0; k < n; ++k)
    {
      const unsigned int c = fe_values.get_fe().system_to_component_index(k).first;
      mean_grad[k] += w * fe_values.shape_grad_component(k, q, c);
    }
  }
  for (auto& g : mean_grad)
    g /= volume;
}

void strain_matrix(const dealii::FEValues<2>& fe_values, unsigned int q,
                   const std::vector<dealii::Tensor<1, 2>>& mean_grad, bool use_bbar,
                   StrainMatrix& B)
{
  const unsigned int n = fe_values.dofs_per_cell;
  B.resize(n);
  for (unsigned int k = 0; k < n; ++k)
  {
    const unsigned int c = fe_values.get_fe().system_to_component_index(k).first;
    const dealii::Tensor<1, 2> g = fe_values.shape_grad_component(k, q, c);
    auto& b = B[k];
    b.fill(0.0);
    if (c == 0)
    {
      b[c11] = use_bbar ? 0.5 * (mean_grad[k][0] + g[0]) : g[0];
      b[c22] = use_bbar ? 0.5 * (mean_grad[k][0] - g[0]) : 0.0;
      b[c12] = g[1];
    }
    else if (c == 1)
    {
      b[c11] = use_bbar ? 0.5 * (mean_grad[k][1] - g[1]) : 0.0;
      b[c22] = use_bbar ? 0.5 * (mean_grad[k][1] + g[1]) : g[1];
      b[c21] = g[0];
    }
    else
    {
      const double N = fe_values.shape_value_component(k, q, c);
      b[c12] = N;
      b[c21] = -N;
      b[c31] = g[0];
      b[c32] = g[1];
    }
  }
}

StrainIncrement strain_increment(const StrainMatrix& B, const std::vector<double>& du)
{
  StrainIncrement e;
  for (std::size_t k = 0; k < B.size(); ++k)
    if (du[k] != 0.0)
      for (unsigned int i = 0; i < n_generalized; ++i)
        e[i] += B[k][i] * du[k];
  return e;
}
} // namespace cosserat::element
