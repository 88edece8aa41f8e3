/// \brief Interfacial tension as a continuum surface force (Brackbill, Kothe & Zemach, JCP 100
/// (1992) 335), in the form the 3D colour-gradient model of Liu, Valocchi & Kang (PRE 85, 046309,
/// 2012) applies through the Guo forcing term:
///
///   F = (sigma / 2) kappa grad phi,   kappa = -div n,   n = grad phi / |grad phi|.
///
/// n points into the R fluid. For an R droplet of radius r, n = -e_r and kappa = 2 / r; grad phi
/// integrates to 2 across the interface, so F integrates to sigma kappa, the Laplace jump
/// p_R - p_B = 2 sigma / r. The force acts only where the phase field changes, through
/// |grad phi|, so no interface cell is flagged.
#pragma once

#include <array>
#include <cmath>

#include "lbm/core/types.hpp"

namespace lbm::colour {

/// Below this |grad phi| the normal is undefined and taken as zero (the bulk of either fluid).
inline constexpr double kNormalThreshold = 1e-8;

template <class T>
LBM_INLINE std::array<T, 3> interface_normal(const std::array<T, 3>& grad) {
  const T m = std::sqrt(grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
  if (!(m > T(kNormalThreshold))) return {T(0), T(0), T(0)};
  return {grad[0] / m, grad[1] / m, grad[2] / m};
}

/// The force density at a cell with phase gradient `grad` and div n = `div_n`.
template <class T>
LBM_INLINE std::array<T, 3> surface_force(T sigma, const std::array<T, 3>& grad, T div_n) {
  const T k = -T(0.5) * sigma * div_n;
  return {k * grad[0], k * grad[1], k * grad[2]};
}

}  // namespace lbm::colour
