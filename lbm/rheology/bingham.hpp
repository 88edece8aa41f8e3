/// \brief Bingham plastic (bi-viscous with the cap nu_max of the relaxation bounds).
///
///   |sigma'| = tau_y + rho nu_p gammadot   where |sigma'| > tau_y, rigid (nu -> nu_max) otherwise.
/// Exact solve: (1 - x) Q/2 = tau_y + 3 nu_p Q x  =>  x = (Q/2 - tau_y) / (Q (1/2 + 3 nu_p)),
/// i.e. tau = tau_p / (1 - 2 tau_y / Q) with tau_p = 1/2 + 3 nu_p. The cap and the floor are applied
/// afterwards by the bounds; because sigma(gammadot) is monotone, clipping the exact tau is the
/// exact solution of the capped (bi-viscous) law.
#pragma once

#include "lbm/core/types.hpp"
#include "lbm/rheology/relaxation.hpp"

namespace lbm {

struct Bingham {
  static constexpr const char* name = "bingham";
  double nu_p = 0.1;    ///< plastic viscosity, lattice units
  double tau_y = 1e-5;  ///< yield stress, lattice units
  TauSolve solve = TauSolve::kExact;

  template <class T>
  LBM_INLINE T tau(index_t, const CellStress<T>& s, T tau_prev) const {
    const T ty = T(tau_y);
    if (solve == TauSolve::kExact) {
      if (s.Q <= T(2) * ty) return infinite_tau<T>();
      return T(tau_from_nu(nu_p)) / (T(1) - T(2) * ty / s.Q);
    }
    const T gd = shear_rate_from_stress(s.Q, s.rho, tau_prev);
    if (!(gd > T(0))) return infinite_tau<T>();
    return T(0.5) + T(3) * (T(nu_p) + ty / (s.rho * gd));
  }
};

}  // namespace lbm
