/// \brief The link between a cell's stress and its relaxation time, shared by all rheologies.
///
/// Lattice units (dx = dt = 1, c_s^2 = 1/3). Let Pi* be the force-corrected non-equilibrium
/// second moment of the pre-collision populations (Krueger et al. 2017, eq. 8.16):
///   Pi*_ab = sum_i c_ia c_ib (f_i - f_i^eq) + (F_a u_b + u_a F_b)/2,
/// and Q = sqrt(2 Pi*_dev : Pi*_dev) the norm of its deviatoric part. With x = 1/(2 tau):
///   strain rate      S = -Pi* / (2 rho c_s^2 tau)      ->  gammadot = sqrt(2 S:S) = 3 Q x / rho
///   viscous stress   sigma' = -(1 - x) Pi*             ->  |sigma'| = sqrt(sigma':sigma'/2) = (1 - x) Q / 2
/// A rheology sigma = rho nu(gammadot, P) gammadot therefore fixes x implicitly through
/// (1 - x) Q / 2 = rho nu(3 Q x / rho, P) (3 Q x / rho); each model solves that equation in closed
/// form ("exact") or evaluates nu with the previous step's tau ("lagged"). Only the deviatoric part
/// enters Q: the trace of Pi* carries the acoustic compression, not shear.
#pragma once

#include "lbm/core/types.hpp"
#include "lbm/units/unit_converter.hpp"

#include <cmath>
#include <limits>

namespace lbm {

/// How the implicit dependence of the strain rate on tau is resolved.
enum class TauSolve {
  kExact,   ///< solve the stress balance in closed form per cell (default)
  kLagged,  ///< strain rate from the previous step's tau, then tau from the viscosity
};

inline const char* to_string(TauSolve s) { return s == TauSolve::kExact ? "exact" : "lagged"; }

template <class T>
struct CellStress {
  T Q;    ///< sqrt(2 Pi*_dev:Pi*_dev)
  T rho;  ///< local lattice density
  T P;    ///< granular pressure c_s^2 (rho - rho_0), already floored at P_min
};

/// Q of the symmetric tensor (xx, yy, zz, xy, xz, yz): sqrt(2 dev:dev), dev its deviatoric part.
template <class T>
LBM_INLINE T deviator_norm(T xx, T yy, T zz, T xy, T xz, T yz) {
  const T tr = (xx + yy + zz) / T(3);
  const T dxx = xx - tr, dyy = yy - tr, dzz = zz - tr;
  return std::sqrt(T(2) * (dxx * dxx + dyy * dyy + dzz * dzz + T(2) * (xy * xy + xz * xz + yz * yz)));
}

/// gammadot = Q / (2 rho c_s^2 tau).
template <class T>
LBM_INLINE T shear_rate_from_stress(T Q, T rho, T tau) {
  return T(1.5) * Q / (rho * tau);
}

/// D = rho sqrt(P / rho_p), the scale of a grain cell's inertial number: I = 3 d Q x / D with
/// x = 1/(2 tau) = omega/2, so that I is compared and solved for without a division.
template <class T>
LBM_INLINE T inertial_scale(T inv_rho_p, const CellStress<T>& s) {
  return s.rho * std::sqrt(s.P * inv_rho_p);
}
/// The inertial number of a cell relaxing with omega = 1/tau, I = (3/2) d Q omega / D, against a
/// range: true outside [lo, hi]. Multiplied through by D > 0: no division, branch-free
/// (vectorised loops count it); hi may be +infinity.
template <class T>
LBM_INLINE bool outside_range(T d, T inv_rho_p, T lo, T hi, const CellStress<T>& s, T omega) {
  const T scale = inertial_scale(inv_rho_p, s), dI = T(1.5) * d * s.Q * omega;
  return (dI < lo * scale) | (dI > hi * scale);
}
/// A grain law's (MuI, MuIRegularised) cell outside its well-posed range [law.wp_lo, law.wp_hi] of
/// I, at the relaxation rate omega = 1/tau.
template <class Law, class T>
LBM_INLINE bool law_ill_posed(const Law& law, const CellStress<T>& s, T omega) {
  return outside_range(T(law.d), T(1 / law.rho_p), T(law.wp_lo), T(law.wp_hi), s, omega);
}
/// A grain law's tau by the solve it names (law.solve): exact, or from the previous step's tau.
/// The fast kernels do not branch on the solve per cell: they fix it per sweep (FixedSolve below).
template <class Law, class T>
LBM_INLINE T law_tau(const Law& law, const CellStress<T>& s, T tau_prev) {
  if (law.solve == TauSolve::kLagged) return law.tau_lagged(s, tau_prev);
  return law.tau_exact(s);
}
template <class T>
LBM_INLINE T infinite_tau() {
  return std::numeric_limits<T>::infinity();
}

/// omega = 1/tau of a rheology at this cell: its own closed form where it has one (MuI), else
/// 1 / its tau (an unyielded cell's infinite tau gives 0).
template <class Rheology, class T>
LBM_INLINE T relaxation_rate(const Rheology& r, index_t n, const CellStress<T>& s, T tau_prev) {
  if constexpr (requires { r.omega(n, s, tau_prev); })
    return r.omega(n, s, tau_prev);
  else
    return T(1) / r.tau(n, s, tau_prev);
}

/// A grain law (MuI, MuIRegularised) with its solve fixed at compile time. A vectorised cell loop
/// must not branch on the solve: GCC takes such a branch out of the loop only while the loop is
/// small enough (it did for double and not for float, whose loop then ran scalar, 4x slower).
template <class Law, TauSolve S>
struct FixedSolve {
  Law law;
  template <class T>
  LBM_INLINE T omega(index_t, const CellStress<T>& s, T tau_prev) const {
    if constexpr (S == TauSolve::kLagged)
      return T(1) / law.tau_lagged(s, tau_prev);
    else if constexpr (requires { law.omega_exact(s); })
      return law.omega_exact(s);
    else
      return T(1) / law.tau_exact(s);
  }
  template <class T>
  LBM_INLINE bool ill_posed(const CellStress<T>& s, T omega) const {
    return law.ill_posed(s, omega);
  }
};

/// fn(the rheology with its solve fixed) for a grain law, fn(rheology) for any other: the kernels
/// choose once per sweep.
template <class Rheology, class Fn>
decltype(auto) with_fixed_solve(const Rheology& r, Fn&& fn) {
  if constexpr (requires {
                  r.solve;
                  r.tau_lagged(CellStress<double>{}, 0.0);
                }) {
    if (r.solve == TauSolve::kLagged) return fn(FixedSolve<Rheology, TauSolve::kLagged>{r});
    return fn(FixedSolve<Rheology, TauSolve::kExact>{r});
  } else {
    return fn(r);
  }
}

}  // namespace lbm
