/// \brief Second-order equilibrium of D3Q19 in the shifted storage g = f - w rho_0 (rho_0 = 1).
///
///   f_i^eq = w_i rho (1 + 3 c.u + 4.5 (c.u)^2 - 1.5 u^2)
///   g_i^eq = f_i^eq - w_i = w_i [ drho + rho (3 c.u + 4.5 (c.u)^2 - 1.5 u^2) ],  drho = rho - 1.
#pragma once

#include "lbm/core/types.hpp"

#include "lbm/lattice/d3q19.hpp"

namespace lbm {

template <class T>
LBM_INLINE T equilibrium_shifted(int i, T drho, T rho, T ux, T uy, T uz, T usq) {
  using L = D3Q19;
  const T cu = T(L::c[i][0]) * ux + T(L::c[i][1]) * uy + T(L::c[i][2]) * uz;
  return T(L::w[i]) * (drho + rho * (T(3) * cu + T(4.5) * cu * cu - T(1.5) * usq));
}

/// The even and odd parts of g_i^eq for a pair (i, opposite i) of compile-time direction i:
///   even = w_i [drho + rho (4.5 (c.u)^2 - 1.5 u^2)],  odd = 3 w_i rho c.u.
/// `base` = drho - 1.5 rho u^2 is shared by every pair (the collision computes it once).
template <class T>
struct EvenOdd {
  T even, odd;
};
template <int I, class T>
LBM_INLINE EvenOdd<T> equilibrium_pair(T base, T rho, T cu) {
  constexpr T w = T(D3Q19::w[I]);
  return {w * (base + T(4.5) * rho * cu * cu), (T(3) * w) * rho * cu};
}

}  // namespace lbm
