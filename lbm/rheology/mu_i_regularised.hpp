/// \brief The partially regularised mu(I) law of Barker & Gray, "Partial regularisation of the
/// incompressible mu(I)-rheology for granular flow", JFM 828 (2017) 5 (material.model =
/// "mu_i_regularised").
///
/// The Jop-Forterre-Pouliquen law is ill posed (rheology/well_posedness.hpp) below I_N1, the lower
/// root of C(I) = 0, and above an upper root. Barker & Gray replace it:
///   I >= I_N1:  mu(I) = (mu_s I0 + mu_m I + mu_inf I^2) / (I0 + I)    (their eq. 6.1)
///   I <  I_N1:  mu(I) = sqrt(alpha / ln(A_minus / I))                   (their eq. 6.3)
/// The low-I branch follows the marginal curve of the criterion, nu = mu^2 / 4 for small nu, which
/// integrates to mu^2 = 2 / ln(A / I); alpha = 1.9 < 2 puts it just inside the well-posed side, for
/// every I down to 0 (their section 6). A_minus = I_N1 exp(alpha / mu(I_N1)^2) joins the branches
/// continuously (their eq. 6.4). The law has no yield stress: mu -> 0 as I -> 0, but only
/// logarithmically (mu = 0.33 at I = 1e-4, 0.29 at 1e-6 for the default glass beads), so the
/// quasi-static bed creeps where plain mu(I) would be rigid, and the viscosity bound tau_max caps
/// that creep exactly as it caps the plain law's rigid bed.
///
/// At high I no function mu(I) keeps the incompressible equations well posed (Barker & Gray's
/// section 5: C > 0 for every law once I is large enough). The mu_inf I^2 term (their choice)
/// moves the upper root from I = 0.72 to 17.5 for mu_inf = 0.05 and the default beads (a smaller
/// mu_inf leaves an ill-posed band above I0 open, 0.84 < I < 9.5 at mu_inf = 0.005); beyond that,
/// in this lattice model, the surface layer is held by the viscosity floor tau_min, where the cell
/// is Newtonian and the equations are well posed. So mu_inf is the high-I treatment, and tau_min
/// the backstop: the cells still outside the range are counted every step.
///
/// In the lattice (relaxation.hpp): with x = 1/(2 tau) and k = 3 d Q / (rho sqrt(P / rho_p)), so
/// that I = k x, the balance (1 - x) Q / 2 = P mu(k x) is
///  - on the upper branch the quadratic of mu_i.hpp with A = Q k / 2 + P mu_inf k^2 (the mu_inf
///    term adds P mu_inf k^2 x^2 to the right-hand side), B and C unchanged;
///  - on the lower branch, for the stress ratio m = (1 - x) s (s = Q / (2 P)), since the law gives
///    x = (A_minus / k) exp(-alpha / m^2): F(m) = m - s (1 - x(m)) = 0, increasing and convex for
///    m < sqrt(2 alpha / 3); Newton from the smaller of s (x = 0) and mu(I_N1), both above the root
///    (mu < mu(I_N1) on this branch) and in that range, converges monotonically from above, and
///    ten steps reach round-off from the worst start (x near 1) (checked against a bisection in
///    tests/unit/rheology_test.cpp); then tau = 1 / (2 x(m)).
/// The root is on the lower branch iff the stress ratio at I_N1, (1 - I_N1 / k) s, is below
/// mu(I_N1). Each branch is evaluated for every cell and one is selected, so a loop over cells
/// vectorises.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "lbm/core/types.hpp"
#include "lbm/rheology/mu_i.hpp"
#include "lbm/rheology/relaxation.hpp"
#include "lbm/rheology/well_posedness.hpp"

namespace lbm {

struct MuIRegularised {
  static constexpr const char* name = "mu_i_regularised";
  static constexpr double kAlpha = 1.9;  ///< Barker & Gray's alpha of the low-I branch
  static constexpr int kNewtonSteps = 10;
  double mu_s = 0.39, mu_m = 0.55, I0 = 0.279, mu_inf = 0.05;
  double d = 1.0;      ///< grain diameter in lattice cells
  double rho_p = 1.0;  ///< grain density in lattice units (1 / phi)
  TauSolve solve = TauSolve::kExact;
  double I_N1 = 0, A_minus = 0;  ///< the branch point and the low branch's constant (derived())
  double wp_lo = 0, wp_hi = std::numeric_limits<double>::infinity();  ///< as MuI's

  /// The law of these parameters with its branch point and constant derived: I_N1 is the lower root
  /// of C(I) = 0 for the Jop-Forterre-Pouliquen law, found by bisection below the inertial number
  /// of the mean friction angle (as Barker & Gray do); A_minus makes mu continuous there.
  MuIRegularised derived() const {
    MuIRegularised r = *this;
    MuI plain;
    plain.mu_s = mu_s, plain.mu_m = mu_m, plain.I0 = I0;
    const double tan_mid = std::tan(0.5 * (std::atan(mu_s) + std::atan(mu_m)));
    double lo = 1e-12, hi = I0 * (tan_mid - mu_s) / (mu_m - tan_mid);
    if (well_posedness_c(plain, lo) < 0) {
      hi = lo;  // well posed down to the scan's end: no branch needed
    } else {
      while (hi - lo > 1e-15 * hi) {
        const double m = 0.5 * (lo + hi);
        (well_posedness_c(plain, m) < 0 ? hi : lo) = m;
      }
    }
    r.I_N1 = 0.5 * (lo + hi);
    const double mu1 = r.upper(r.I_N1);
    r.A_minus = r.I_N1 * std::exp(kAlpha / (mu1 * mu1));
    return r;
  }

  double upper(double I) const { return (mu_s * I0 + mu_m * I + mu_inf * I * I) / (I0 + I); }
  double mu_of_I(double I) const {
    if (!(I > 0)) return 0.0;
    return I >= I_N1 ? upper(I) : std::sqrt(kAlpha / std::log(A_minus / I));
  }
  double dmu_dI(double I) const {
    if (I >= I_N1)
      return ((mu_m + 2 * mu_inf * I) * (I0 + I) - (mu_s * I0 + mu_m * I + mu_inf * I * I)) / ((I0 + I) * (I0 + I));
    const double L = std::log(A_minus / I);
    return std::sqrt(kAlpha / L) / (2 * I * L);
  }

  template <class T>
  LBM_INLINE bool ill_posed(const CellStress<T>& s, T omega) const {
    return law_ill_posed(*this, s, omega);
  }

  template <class T>
  LBM_INLINE T tau(index_t, const CellStress<T>& s, T tau_prev) const {
    return law_tau(*this, s, tau_prev);
  }

  template <class T>
  LBM_INLINE T tau_exact(const CellStress<T>& s) const {
    const T half_q = T(0.5) * s.Q;
    const T ms = T(mu_s), in1 = T(I_N1);
    const T k = inertial_k(d, rho_p, s);
    // Upper branch: the quadratic with the mu_inf I^2 term in A.
    const T tau_upper = T(1) / quadratic_omega(half_q * k + s.P * T(mu_inf) * k * k,
                                               s.P * T(mu_m) * k - half_q * (k - T(I0)), T(I0) * (half_q - s.P * ms));
    // Lower branch: Newton on the stress ratio m, from the smaller of s (x = 0) and mu(I_N1),
    // both above the root and in the convex range.
    const T ratio = half_q / s.P;
    const T log_a_over_k = T(std::log(A_minus)) - std::log(k);
    const T mu_n1 = T(upper(I_N1));
    T m = std::min(ratio, mu_n1);
    for (int it = 0; it < kNewtonSteps; ++it) {
      const T a_m2 = T(kAlpha) / (m * m);
      const T x = std::exp(log_a_over_k - a_m2);
      const T F = m - ratio * (T(1) - x);
      const T dF = T(1) + T(2) * ratio * x * a_m2 / m;
      m = std::max(m - F / dF, T(1e-3) * ratio);
    }
    const T tau_lower = T(0.5) * std::exp(T(kAlpha) / (m * m) - log_a_over_k);  // 1 / (2 x)
    const bool lower = (T(1) - in1 / k) * half_q < s.P * mu_n1;
    return s.Q > T(0) ? (lower ? tau_lower : tau_upper) : infinite_tau<T>();
  }

  /// The strain rate from the previous tau, then tau from the viscosity (as MuI::tau_lagged).
  template <class T>
  LBM_INLINE T tau_lagged(const CellStress<T>& s, T tau_prev) const {
    const T sqrt_p = std::sqrt(s.P * T(1.0 / rho_p));
    const T gd = shear_rate_from_stress(s.Q, s.rho, tau_prev);
    const T I = T(d) * gd / sqrt_p;
    const T up = (T(mu_s) * T(I0) + T(mu_m) * I + T(mu_inf) * I * I) / (T(I0) + I);
    const T low = std::sqrt(T(kAlpha) / std::log(T(A_minus) / std::max(I, std::numeric_limits<T>::min())));
    const T mu = I >= T(I_N1) ? up : low;
    return gd > T(0) ? T(0.5) + T(3) * mu * s.P / (s.rho * gd) : infinite_tau<T>();
  }
};

}  // namespace lbm
