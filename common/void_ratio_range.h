#pragma once
/**
 * @file
 * The one range check of an initial void ratio, used wherever one is set
 * (the material sections' constants in cosserat and cosserat-point, the
 * initial-state sources of the finite-element problems): e0 must lie in
 * (e_min, e_c (1 + margin)) of the law, the bounds of
 * MaterialLaw::void_ratio_limits(); (0, infinity) for laws without e.
 */

#include <string>
#include <utility>

namespace cosserat
{
/// The margin above the critical void ratio when none is given [-].
inline constexpr double default_void_ratio_margin = 0.1;

/// Refuse @p e outside (limits.first, limits.second (1 + margin)) with an
/// InputError "ORIGIN: the void ratio E[ at PLACE] lies outside the range
/// (LOW, HIGH) allowed by 'MATERIAL' (...)". @p place may be empty, e.g.
/// "(x, y) = (1, 2) mm".
void check_void_ratio(double e, const std::pair<double, double>& limits, double margin,
                      const std::string& origin, const std::string& place,
                      const std::string& material);
} // namespace cosserat
