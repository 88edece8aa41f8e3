/// \brief mu(I) rheology of dense granular flow (Jop, Forterre & Pouliquen, Nature 441 (2006) 727).
///
///   |sigma'| = mu(I) P,   mu(I) = mu_s + (mu_m - mu_s) / (1 + I0 / I),   I = d gammadot / sqrt(P / rho_p)
///   nu = min(mu(I) P / (rho gammadot), nu_max)                     (the cap lives in the bounds)
/// rho is the local lattice density, which equals the bulk density phi rho_p up to the
/// compressibility budget; using it makes the applied stress exactly mu(I) P. In lattice units
/// rho_p = 1 / phi (the lattice reference density rho_0 = 1 is the bulk density phi rho_p).
///
/// Exact solve: with x = 1/(2 tau) and k = 3 d Q / (rho sqrt(P/rho_p)), so that
/// I = k x, the balance (1 - x) Q/2 = P [mu_s + (mu_m - mu_s) k x / (I0 + k x)] is the quadratic
///   A x^2 + B x - C = 0,  A = Q k / 2,  B = P mu_m k - (Q/2)(k - I0),  C = I0 (Q/2 - P mu_s).
/// For Q/2 <= mu_s P the cell is unyielded (tau -> tau_max). Otherwise C > 0, A > 0 and the
/// positive root is unique; it is taken in the cancellation-free form 2C / (B + sqrt(B^2 + 4AC))
/// when B > 0 (the textbook form loses an order of magnitude in double).
#pragma once

#include <cmath>
#include <limits>

#include "lbm/core/types.hpp"
#include "lbm/rheology/relaxation.hpp"

namespace lbm {

/// k = 3 d Q / (rho sqrt(P / rho_p)), so that a cell's inertial number is I = k x, x = 1/(2 tau).
template <class T>
LBM_INLINE T inertial_k(double d, double rho_p, const CellStress<T>& s) {
  return T(3) * T(d) * s.Q / (s.rho * std::sqrt(s.P * T(1.0 / rho_p)));
}

/// The tau of the positive root x = 1/(2 tau) of A x^2 + B x - C = 0, with
/// B = P mu_m k - (Q/2)(k - I0) and C = I0 (Q/2 - P mu_s) (a yielded cell: C > 0), in the
/// cancellation-free form when B > 0; x = num / den, so tau = den / (2 num): one division.
template <class T>
LBM_INLINE T quadratic_tau(const CellStress<T>& s, T k, T A, T mu_s, T mu_m, T I0) {
  const T half_q = T(0.5) * s.Q;
  const T B = s.P * mu_m * k - half_q * (k - I0);
  const T C = I0 * (half_q - s.P * mu_s);
  const T disc = std::sqrt(B * B + T(4) * A * C);
  const T num = B > T(0) ? T(2) * C : disc - B;
  const T den = B > T(0) ? B + disc : T(2) * A;
  return T(0.5) * den / num;
}

struct MuI {
  static constexpr const char* name = "mu_i";
  double mu_s = 0.39, mu_m = 0.55, I0 = 0.279;
  double d = 1.0;      ///< grain diameter in lattice cells
  double rho_p = 1.0;  ///< grain density in lattice units (1 / phi)
  TauSolve solve = TauSolve::kExact;

  /// The range of I in which the law is well posed (rheology/well_posedness.hpp), set by the scene;
  /// a yielded cell outside it is counted each step. Default: everything counts as well posed.
  double wp_lo = 0, wp_hi = std::numeric_limits<double>::infinity();

  double mu_of_I(double I) const { return I > 0 ? mu_s + (mu_m - mu_s) / (1.0 + I0 / I) : mu_s; }
  double dmu_dI(double I) const { return (mu_m - mu_s) * I0 / ((I + I0) * (I + I0)); }

  /// True if the cell, at this tau, has its inertial number outside the well-posed range.
  template <class T>
  LBM_INLINE bool ill_posed(const CellStress<T>& s, T tau) const {
    return law_ill_posed(*this, s, tau);
  }

  /// Each solve is branch-free, so that a loop over cells vectorises (an unselected lane's NaN or
  /// infinity is discarded); the choice of solve is the same for every cell, so the compiler takes
  /// it out of the loop.
  template <class T>
  LBM_INLINE T tau(index_t, const CellStress<T>& s, T tau_prev) const {
    return law_tau(*this, s, tau_prev);
  }
  /// The positive root of A x^2 + B x - C = 0, x = 1/(2 tau); unyielded below mu_s P.
  template <class T>
  LBM_INLINE T tau_exact(const CellStress<T>& s) const {
    const T half_q = T(0.5) * s.Q, k = inertial_k(d, rho_p, s);
    const T tau = quadratic_tau(s, k, half_q * k, T(mu_s), T(mu_m), T(I0));
    return half_q <= s.P * T(mu_s) ? infinite_tau<T>() : tau;
  }
  /// The strain rate from the previous tau, then tau from the viscosity.
  template <class T>
  LBM_INLINE T tau_lagged(const CellStress<T>& s, T tau_prev) const {
    const T ms = T(mu_s), mm = T(mu_m), i0 = T(I0);
    const T sqrt_p = std::sqrt(s.P * T(1.0 / rho_p));
    const T gd = shear_rate_from_stress(s.Q, s.rho, tau_prev);
    // mu(I) = mu_s + (mu_m - mu_s) I / (I + I0) with I = d gd / sqrt_p: one division.
    const T dgd = T(d) * gd;
    const T mu = ms + (mm - ms) * dgd / (dgd + i0 * sqrt_p);
    return gd > T(0) ? T(0.5) + T(3) * mu * s.P / (s.rho * gd) : infinite_tau<T>();
  }
};

}  // namespace lbm
