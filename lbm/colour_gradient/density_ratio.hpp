/// \brief Two fluids of different density on one lattice: the colour-gradient model's per-colour
/// equilibrium and the stress correction that goes with it.
///
/// Fluid k (rest density rho_k0) has the equilibrium
///   f_i^k,eq = rho_k (phi_i^k + w_i [3 c_i.u + 4.5 (c_i.u)^2 - 1.5 u^2]),
///   phi_0^k = alpha_k, phi_i^k = 3 w_i (1 - alpha_k) / 2 (i > 0),
/// so its pressure is rho_k c_k^2 with c_k^2 = (1 - alpha_k) / 2 (Grunau, Chen & Eggert, Phys.
/// Fluids A 5 (1993) 2557; on D3Q19, phi_i = (1 - alpha) / 12 on the axes and / 24 on the
/// diagonals, Leclaire et al., PRE 85 (2012) 066701). A flat interface at rest is in pressure
/// balance when rho_R0 c_R^2 = rho_B0 c_B^2: the lighter fluid keeps the lattice's c^2 = 1/3
/// (alpha = 1/3, the usual weights), the heavier one rho_light / rho_heavy of it. The total
/// equilibrium is the usual one with rho replaced by 3 p in the velocity-free part of the moving
/// directions, p = sum_k rho_k c_k^2.
///
/// The Chapman-Enskog expansion of this equilibrium gives the stress
///   nu [grad(rho u) + grad(rho u)^T] + delta sum_k (1/3 - c_k^2) div(rho_k u) ...
/// instead of rho nu [grad u + grad u^T]: across an interface where rho jumps, the error terms
/// nu (u grad rho + (u grad rho)^T) are as large as the stress itself. They are removed by a
/// source with the second moment
///   S_ab = (1/3) (u_a d_b rho + u_b d_a rho) + delta_ab sum_k (1/3 - c_k^2) u.grad rho_k,
/// projected as S_i = 4.5 w_i (c_ia c_ib - delta_ab / 3) S_ab and added with the factor
/// (1 - omega / 2) of a Guo source (Huang, Huang & Lu, Comput. Fluids 93 (2014) 164; Ba, Liu, Li
/// & Lu, PRE 94 (2016) 023310, whose MRT form this is in populations).
///
/// The source is added per cell, but the stress acts on the links: in a steady layered flow the
/// momentum flux through the link between cells y and y + 1 takes the mean of the two cells'
/// sources, while the error it must cancel is u (rho(y + 1) - rho(y)). The mean of two central
/// differences is the link difference plus a quarter of its second difference, which across an
/// interface 4-5 cells wide is not small: a Couette flow of equal dynamic viscosities at density
/// ratio 10 came out 2.5 % wrong in the bulk (6.5 % in the interface), the same at 32, 64 and 128
/// cells, because the error goes with u, not with the shear. The gradient is therefore taken as
/// g - (1/4) delta_a^2 g along each axis a (link_consistent below), which leaves an error of
/// fourth order in the interface width: 0.33 % in the bulk, 1.2 % in the interface
/// (tests/verification/colour_gradient_test.cpp, docs/two-phase.md).
///
/// With rho_R0 = rho_B0 every c_k^2 is 1/3 and the model is the density-matched one.
#pragma once

#include <algorithm>
#include <array>
#include <vector>
#include "lbm/colour_gradient/phase_field.hpp"
#include "lbm/core/error.hpp"
#include "lbm/core/types.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm::colour {

struct DensityRatio {
  double rho_r0 = 1, rho_b0 = 1;  ///< rest densities, lattice units
  double cs2_r = 1.0 / 3, cs2_b = 1.0 / 3;

  static DensityRatio of(double rho_r0, double rho_b0) {
    if (!(rho_r0 > 0) || !(rho_b0 > 0)) throw Error("colour gradient: the densities must be positive");
    const double light = std::min(rho_r0, rho_b0);
    return {rho_r0, rho_b0, light / (3 * rho_r0), light / (3 * rho_b0)};
  }
  bool matched() const { return rho_r0 == rho_b0; }

  /// (rho_R, rho_B) of a cell at pressure p whose normalised densities are a (R) and 1 - a (B):
  /// p = (rho_light / 3) (rho_R / rho_R0 + rho_B / rho_B0).
  std::array<double, 2> densities_at(double a, double p) const {
    const double s = 3 * p / std::min(rho_r0, rho_b0);
    return {rho_r0 * a * s, rho_b0 * (1 - a) * s};
  }
  /// The pressure at rest of a column under gravity g (downwards): p_top at y_top, then down to
  /// y = 0 by dp = rho g per cell, with a(y) the R share of cell y (densities_at). Entry y is
  /// cell y's pressure.
  template <class Share>
  std::vector<double> hydrostatic_column(int y_top, double p_top, double g, Share a) const {
    std::vector<double> p(std::size_t(y_top + 1), 0.0);
    double pp = p_top;
    for (int y = y_top; y >= 0; --y) {
      p[std::size_t(y)] = pp;
      const auto rho = densities_at(a(y), pp);
      pp += (rho[0] + rho[1]) * g;
    }
    return p;
  }

  /// The order parameter of the normalised densities (phase_field.hpp).
  template <class T>
  LBM_INLINE T phi(T rho_r, T rho_b) const {
    return order_parameter(rho_r, rho_b, T(rho_r0), T(rho_b0));
  }
  template <class T>
  LBM_INLINE T pressure(T rho_r, T rho_b) const {
    return T(cs2_r) * rho_r + T(cs2_b) * rho_b;
  }
  /// Kinematic viscosity at order parameter phi (phase_field.hpp).
  template <class T>
  LBM_INLINE T viscosity(T phi, T nu_r, T nu_b) const {
    return harmonic_viscosity(phi, nu_r, nu_b, T(rho_r0), T(rho_b0));
  }
};

/// The second-moment source S_ab (xx, yy, zz, xy, xz, yz) that takes the density-gradient error
/// out of the stress; grad_r and grad_b are the gradients of rho_R and rho_B.
template <class T>
LBM_INLINE std::array<T, 6> stress_correction(const DensityRatio& d, const std::array<T, 3>& u,
                                              const std::array<T, 3>& grad_r, const std::array<T, 3>& grad_b) {
  const std::array<T, 3> g{grad_r[0] + grad_b[0], grad_r[1] + grad_b[1], grad_r[2] + grad_b[2]};
  const T third = T(1) / T(3);
  const T bulk = (third - T(d.cs2_r)) * (u[0] * grad_r[0] + u[1] * grad_r[1] + u[2] * grad_r[2]) +
                 (third - T(d.cs2_b)) * (u[0] * grad_b[0] + u[1] * grad_b[1] + u[2] * grad_b[2]);
  return {T(2) * third * u[0] * g[0] + bulk,   T(2) * third * u[1] * g[1] + bulk,
          T(2) * third * u[2] * g[2] + bulk,   third * (u[0] * g[1] + u[1] * g[0]),
          third * (u[0] * g[2] + u[2] * g[0]), third * (u[1] * g[2] + u[2] * g[1])};
}

/// The a-component of a gradient from its cell-centred values g at x - e_a, x, x + e_a: g minus a
/// quarter of its second difference, so that the mean over the two cells of a link is the link's
/// own difference to third order.
template <class T>
LBM_INLINE T link_consistent(T centre, T up, T down) {
  return centre - T(0.25) * (up - T(2) * centre + down);
}

/// 4.5 w_i (c_ia c_ib - delta_ab / 3) S_ab for direction i: the population with second moment S.
template <class T>
LBM_INLINE T second_moment_source(int i, const std::array<T, 6>& s) {
  using L = D3Q19;
  const T cx = T(L::c[i][0]), cy = T(L::c[i][1]), cz = T(L::c[i][2]);
  const T trace = s[0] + s[1] + s[2];
  const T cc =
      cx * cx * s[0] + cy * cy * s[1] + cz * cz * s[2] + T(2) * (cx * cy * s[3] + cx * cz * s[4] + cy * cz * s[5]);
  return T(4.5 * L::w[i]) * (cc - trace / T(3));
}

}  // namespace lbm::colour
