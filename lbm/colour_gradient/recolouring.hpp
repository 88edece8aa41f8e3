/// \brief Recolouring (Latva-Kokko & Rothman, PRE 71, 056702, 2005): after the collision of the
/// total populations f_i, the colours are split so that each moves towards its own fluid,
///
///   R_i = (rho_R / rho) f_i + beta (rho_R rho_B / rho) s w_i cos(theta_i),
///   B_i = (rho_B / rho) f_i - beta (rho_R rho_B / rho) s w_i cos(theta_i),
///
/// with cos(theta_i) = c_i . grad phi / (|c_i| |grad phi|); the weight of the separating term is
/// the velocity-free equilibrium f_i^eq(u = 0) = s w_i rho of the moving directions, s = 3 p / rho
/// (1 for equal densities; colour_gradient/density_ratio.hpp). Each colour's mass in the cell is kept exactly (sum_i
/// w_i cos theta_i = 0), so is the total population of every direction. beta in (0, 1] sets the interface width: about
/// 0.7 gives 3-5 cells; smaller beta is wider and smoother, larger sharper but with stronger lattice pinning.
#pragma once

#include <array>
#include <cmath>

#include "lbm/colour_gradient/surface_tension.hpp"
#include "lbm/core/types.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm::colour {

/// Splits the post-collision total populations f[0..18] into r[] and b[].
template <class T>
LBM_INLINE void recolour(const T* f, T rho_r, T rho_b, const std::array<T, 3>& grad, T beta, T eq_scale, T* r, T* b) {
  using L = D3Q19;
  const T rho = rho_r + rho_b;
  const T share = rho > T(0) ? rho_r / rho : T(0);
  const std::array<T, 3> n = interface_normal(grad);
  const T sep = rho > T(0) ? beta * eq_scale * rho_r * rho_b / rho : T(0);
  for (int i = 0; i < L::Q; ++i) {
    const auto& c = L::c[i];
    const T cn = T(c[0]) * n[0] + T(c[1]) * n[1] + T(c[2]) * n[2];
    const T len = i == 0 ? T(1) : std::sqrt(T(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]));
    const T s = sep * T(L::w[i]) * cn / len;
    r[i] = share * f[i] + s;
    b[i] = f[i] - r[i];
  }
}

}  // namespace lbm::colour
