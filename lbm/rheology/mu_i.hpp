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
/// when B > 0 (the textbook form loses an order of magnitude in double). The collision needs
/// omega = 1/tau = 2x: the balance multiplied through by D = rho sqrt(P/rho_p) (k = 3 d Q / D) is
/// solved for omega directly, with one division (the root) and one square root besides D's, and
/// the well-posedness test compares I D with the bounds times D (no division either).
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

/// The positive root omega = 2x (x = 1/(2 tau)) of A x^2 + B x - C = 0 for a yielded cell (A > 0,
/// C > 0), each coefficient multiplied by the same positive factor (mu(I): D, the inertial scale),
/// in the cancellation-free form 4C / (B + sqrt(B^2 + 4AC)) when B > 0: one division, one root.
/// 0 where `yielded` is false. (The quotient's operands are selected, not the quotient: a select
/// after the division made GCC branch around it, and the float cell loop then ran scalar.)
template <class T>
LBM_INLINE T quadratic_omega(T A, T B, T C, bool yielded = true) {
  const T disc = std::sqrt(B * B + T(4) * A * C);
  const T num = B > T(0) ? T(4) * C : disc - B;
  const T den = B > T(0) ? B + disc : A;
  return (yielded ? num : T(0)) / (yielded ? den : T(1));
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

  /// True if the cell, relaxing at omega = 1/tau, has its inertial number outside the well-posed range.
  template <class T>
  LBM_INLINE bool ill_posed(const CellStress<T>& s, T omega) const {
    return law_ill_posed(*this, s, omega);
  }
  /// Each solve is branch-free, so that a loop over cells vectorises (an unselected lane's NaN or
  /// infinity is discarded); the fast kernels fix the choice of solve per sweep (FixedSolve,
  /// rheology/relaxation.hpp) instead of branching on it here. omega = 1/tau is what the collision
  /// needs (0: unyielded).
  template <class T>
  LBM_INLINE T omega(index_t, const CellStress<T>& s, T tau_prev) const {
    if (solve == TauSolve::kLagged) return T(1) / tau_lagged(s, tau_prev);
    return omega_exact(s);
  }
  template <class T>
  LBM_INLINE T tau(index_t, const CellStress<T>& s, T tau_prev) const {
    if (solve == TauSolve::kLagged) return tau_lagged(s, tau_prev);
    return T(1) / omega_exact(s);
  }
  /// The positive root of the balance in omega = 2x, multiplied through by D = rho sqrt(P/rho_p)
  /// (k = a Q / D, a = 3 d): A D = a Q^2 / 2, B D = a Q P mu_m - (Q/2)(a Q - I0 D),
  /// C D = I0 D (Q/2 - P mu_s); no division for k. 0 (tau infinite) below mu_s P.
  template <class T>
  LBM_INLINE T omega_exact(const CellStress<T>& s) const {
    const T half_q = T(0.5) * s.Q, aq = T(3 * d) * s.Q, D = inertial_scale(T(1 / rho_p), s), i0 = T(I0);
    const T A = half_q * aq;
    const T B = aq * s.P * T(mu_m) - half_q * (aq - i0 * D);
    const T C = i0 * D * (half_q - s.P * T(mu_s));
    return quadratic_omega(A, B, C, half_q > s.P * T(mu_s));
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
