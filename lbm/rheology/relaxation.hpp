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

/// The inertial number of a cell at this tau, I = d gammadot / sqrt(P / rho_p), against a range:
/// true outside [lo, hi]. Branch-free (vectorised loops count it).
template <class T>
LBM_INLINE bool outside_range(T d, T rho_p, T lo, T hi, const CellStress<T>& s, T tau) {
  const T I = d * shear_rate_from_stress(s.Q, s.rho, tau) / std::sqrt(s.P / rho_p);
  return (I < lo) | (I > hi);
}

/// A grain law's (MuI, MuIRegularised) cell outside its well-posed range [law.wp_lo, law.wp_hi] of I.
template <class Law, class T>
LBM_INLINE bool law_ill_posed(const Law& law, const CellStress<T>& s, T tau) {
  return outside_range(T(law.d), T(law.rho_p), T(law.wp_lo), T(law.wp_hi), s, tau);
}

/// A grain law's tau by the solve it names (law.solve): exact, or from the previous step's tau.
/// The choice is the same for every cell, so the compiler takes it out of a vectorised loop.
template <class Law, class T>
LBM_INLINE T law_tau(const Law& law, const CellStress<T>& s, T tau_prev) {
  if (law.solve == TauSolve::kLagged) return law.tau_lagged(s, tau_prev);
  return law.tau_exact(s);
}

template <class T>
LBM_INLINE T infinite_tau() {
  return std::numeric_limits<T>::infinity();
}

}  // namespace lbm
