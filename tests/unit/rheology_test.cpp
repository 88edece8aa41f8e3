// The closed-form tau of each rheology against a converged
// iteration of the same stress balance, on random states.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "lbm/rheology/bingham.hpp"
#include "lbm/rheology/bounds.hpp"
#include "lbm/rheology/mu_i.hpp"
#include "lbm/rheology/mu_i_regularised.hpp"
#include "lbm/rheology/well_posedness.hpp"

namespace lbm {
namespace {

/// Root of (1 - x) Q/2 - stress(x) = 0 on (0, 1) by bisection in long double, iterated until the
/// bracket stops shrinking: the converged reference for the closed forms.
template <class Stress>
long double bisect_x(long double Q, Stress stress) {
  long double lo = 0, hi = 1;
  for (int it = 0; it < 20000; ++it) {
    const long double mid = 0.5L * (lo + hi);
    if (mid == lo || mid == hi) break;
    ((1 - mid) * Q / 2 - stress(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5L * (lo + hi);
}

TEST(MuIClosedForm, MatchesConvergedIterationOnRandomStates) {
  std::mt19937_64 rng(12345);
  auto log_uniform = [&](double a, double b) {
    return std::exp(std::uniform_real_distribution<double>(std::log(a), std::log(b))(rng));
  };
  int tested = 0;
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    MuI m;
    m.d = log_uniform(0.1, 10.0);
    m.rho_p = 1.0 / 0.6;
    const double Q = log_uniform(1e-8, 1e-1), P = log_uniform(1e-6, 1e-2);
    const double rho = std::uniform_real_distribution<double>(0.95, 1.05)(rng);
    if (Q / 2 <= P * m.mu_s) continue;  // unyielded: no root, tau = tau_max
    const double tau = m.tau<double>(0, {Q, rho, P}, 0.0);
    const long double kk = 3.0L * m.d * Q / (rho * std::sqrt((long double)P / m.rho_p));
    const long double x = bisect_x(Q, [&](long double xx) {
      const long double I = kk * xx;
      return P * (m.mu_s + (m.mu_m - m.mu_s) / (1 + m.I0 / I));
    });
    const double ref = double(0.5L / x);
    worst = std::max(worst, std::abs(tau / ref - 1));
    ++tested;
  }
  std::printf("mu(I): %d yielded random states, worst relative tau difference %.2e\n", tested, worst);
  EXPECT_GT(tested, 5000);
  EXPECT_LT(worst, 1e-12) << "closed-form mu(I) tau vs converged bisection: worst relative difference " << worst
                          << ", bound 1e-12";
}

TEST(MuIClosedForm, SolvesTheStressBalanceAndLaggedFixedPointAgrees) {
  MuI exact, lagged;
  exact.d = lagged.d = 2.0;
  exact.rho_p = lagged.rho_p = 1 / 0.6;
  lagged.solve = TauSolve::kLagged;
  const double Q = 1e-3, P = 1e-3, rho = 1.0;
  const double tau = exact.tau<double>(0, {Q, rho, P}, 0.0);
  const double x = 0.5 / tau, gd = 3 * Q * x / rho;
  const double I = exact.d * gd / std::sqrt(P / exact.rho_p);
  EXPECT_NEAR((1 - x) * Q / 2, exact.mu_of_I(I) * P, 1e-15) << "stress balance at the closed-form tau";
  // The exact tau is the fixed point of the lagged update.
  EXPECT_NEAR(lagged.tau<double>(0, {Q, rho, P}, tau), tau, 1e-12 * tau);
  EXPECT_TRUE(std::isinf(exact.tau<double>(0, {2 * P * 0.38, rho, P}, 0.0))) << "below mu_s P must be unyielded";
}

// Barker et al. (2015): the Jop-Forterre-Pouliquen law of the default glass beads is well posed only
// for intermediate I. The edges are the roots of C(I) = 0, independently of the scan: C changes sign
// across each, and a bisection of C alone (written out here) finds the same roots.
TEST(WellPosedness, PlainMuIIsWellPosedOnlyBetween0p039And0p72) {
  MuI law;
  const auto ranges = well_posed_ranges(law);
  ASSERT_EQ(ranges.size(), 1u);
  auto root = [&](double a, double b) {
    const bool sa = well_posedness_c(law, a) < 0;
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (a + b);
      ((well_posedness_c(law, m) < 0) == sa ? a : b) = m;
    }
    return 0.5 * (a + b);
  };
  EXPECT_NEAR(ranges[0].lo, root(0.01, 0.1), 1e-10);
  EXPECT_NEAR(ranges[0].hi, root(0.3, 3.0), 1e-9);
  EXPECT_NEAR(ranges[0].lo, 0.03891, 1e-4);
  EXPECT_NEAR(ranges[0].hi, 0.7169, 1e-3);
  EXPECT_GT(well_posedness_c(law, 1e-4), 0) << "near yield: ill posed";
  EXPECT_LT(well_posedness_c(law, law.I0), 0);
  EXPECT_GT(well_posedness_c(law, 5.0), 0) << "fast flow: ill posed";
}

// Barker & Gray (2017): the regularised law is continuous at I_N1, the lower edge of the plain law's
// range, and well posed from I = 0 up to its upper root (17.5 with mu_inf = 0.05); with mu_inf = 0
// its upper branch is the plain law and the upper edge stays at 0.72.
TEST(WellPosedness, RegularisedMuIIsWellPosedFromZeroToItsUpperRoot) {
  MuIRegularised law = MuIRegularised{}.derived();
  EXPECT_NEAR(law.I_N1, 0.0389083, 1e-6);
  EXPECT_NEAR(law.mu_of_I(law.I_N1 * (1 - 1e-12)), law.mu_of_I(law.I_N1), 1e-10) << "continuous at I_N1";
  const auto ranges = well_posed_ranges(law);
  ASSERT_EQ(ranges.size(), 1u);
  EXPECT_EQ(ranges[0].lo, 0.0);
  EXPECT_NEAR(ranges[0].hi, 17.477, 0.01);
  for (double I : {1e-10, 1e-6, 1e-3, 0.03}) EXPECT_LT(well_posedness_c(law, I), 0) << I;
  // It creeps below mu_s, logarithmically.
  EXPECT_NEAR(law.mu_of_I(1e-6), 0.2946, 1e-3);
  EXPECT_NEAR(law.mu_of_I(1e-4), 0.3316, 1e-3);
  MuIRegularised no_inf = law;
  no_inf.mu_inf = 0;
  no_inf = no_inf.derived();
  EXPECT_NEAR(main_well_posed_range(no_inf, no_inf.I0).hi, 0.7169, 1e-3);
}

// The regularised law's tau on random states, on both branches, against a converged bisection of
// the same stress balance (1 - x) Q / 2 = P mu(k x) in long double.
TEST(MuIRegularised, ClosedFormAndNewtonMatchConvergedIterationOnRandomStates) {
  std::mt19937_64 rng(2017);
  auto log_uniform = [&](double a, double b) {
    return std::exp(std::uniform_real_distribution<double>(std::log(a), std::log(b))(rng));
  };
  int lower = 0, upper = 0;
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    MuIRegularised m;
    m.d = log_uniform(0.1, 10.0);
    m.rho_p = 1.0 / 0.6;
    m = m.derived();
    const double P = log_uniform(1e-6, 1e-2), ratio = log_uniform(0.05, 3.0), Q = 2 * ratio * P;
    const double rho = std::uniform_real_distribution<double>(0.95, 1.05)(rng);
    const double tau = m.tau<double>(0, {Q, rho, P}, 0.0);
    const long double kk = 3.0L * m.d * Q / (rho * std::sqrt((long double)P / m.rho_p));
    const long double x = bisect_x(Q, [&](long double xx) {
      const long double I = kk * xx;
      const long double mu = I >= m.I_N1 ? (m.mu_s * m.I0 + m.mu_m * I + m.mu_inf * I * I) / (m.I0 + I)
                                         : std::sqrt(MuIRegularised::kAlpha / std::log(m.A_minus / I));
      return P * mu;
    });
    const double ref = double(0.5L / x);
    if (ref > 1e8) continue;  // far past any tau_max: the bisection's resolution, not the law's
    (kk * x < m.I_N1 ? lower : upper) += 1;
    worst = std::max(worst, std::abs(tau / ref - 1));
  }
  std::printf(
      "regularised mu(I): %d states on the lower branch, %d on the upper, worst relative tau difference "
      "%.2e\n",
      lower, upper, worst);
  EXPECT_GT(lower, 3000);
  EXPECT_GT(upper, 3000);
  EXPECT_LT(worst, 1e-11);
}

TEST(BinghamClosedForm, MatchesConvergedIteration) {
  std::mt19937_64 rng(7);
  double worst = 0;
  for (int k = 0; k < 5000; ++k) {
    Bingham b;
    b.nu_p = std::uniform_real_distribution<double>(0.005, 2.0)(rng);
    b.tau_y = std::exp(std::uniform_real_distribution<double>(std::log(1e-8), std::log(1e-2))(rng));
    const double Q = 2 * b.tau_y * std::uniform_real_distribution<double>(1.001, 1e3)(rng);
    const double tau = b.tau<double>(0, {Q, 1.0, 0.0}, 0.0);
    const long double x = bisect_x(Q, [&](long double xx) { return b.tau_y + 3.0L * b.nu_p * Q * xx; });
    worst = std::max(worst, std::abs(tau / double(0.5L / x) - 1));
  }
  EXPECT_LT(worst, 1e-12) << "Bingham closed form vs bisection: worst relative difference " << worst << ", bound 1e-12";
}

// The kernels solve mu(I) for omega = 1/tau with every coefficient multiplied by D = rho sqrt(P/rho_p)
// (products of Q and P down to 1e-16 and below): in float the root must track the double one over
// the states a drum has, from the pressure floor (1e-8) to the bottom of a deep bed.
TEST(MuIClosedForm, FloatRootTracksDouble) {
  std::mt19937_64 rng(99);
  auto log_uniform = [&](double a, double b) {
    return std::exp(std::uniform_real_distribution<double>(std::log(a), std::log(b))(rng));
  };
  MuI m;
  m.d = 0.35, m.rho_p = 1.0 / 0.6;
  double worst = 0;
  int tested = 0;
  for (int k = 0; k < 20000; ++k) {
    const double P = log_uniform(1e-8, 1e-2), Q = 2 * P * log_uniform(0.4, 50.0);
    const double rho = std::uniform_real_distribution<double>(0.97, 1.03)(rng);
    if (Q / 2 <= P * m.mu_s) continue;
    // The same (float) state in both precisions: the root's own rounding, not that of its inputs
    // (near yield, C ~ Q/2 - mu_s P, rounding Q and P to float alone moves the root by 2e-6).
    const float qf = float(Q), rf = float(rho), pf = float(P);
    const float wf = m.omega_exact<float>({qf, rf, pf});
    const double wd = m.omega_exact<double>({double(qf), double(rf), double(pf)});
    worst = std::max(worst, std::abs(double(wf) / wd - 1));
    ++tested;
  }
  std::printf("mu(I) omega root: %d yielded states, worst relative float-double difference %.2e\n", tested, worst);
  EXPECT_GT(tested, 10000);
  EXPECT_LT(worst, 1e-5) << "float root vs double root (a few times the worst seen)";
}

// The well-posedness test multiplied through by D (no division) against the inertial number itself.
TEST(WellPosedness, TestInOmegaAgreesWithTheInertialNumber) {
  std::mt19937_64 rng(5);
  auto log_uniform = [&](double a, double b) {
    return std::exp(std::uniform_real_distribution<double>(std::log(a), std::log(b))(rng));
  };
  MuI m;
  m.d = 0.35, m.rho_p = 1.0 / 0.6, m.wp_lo = 0.0389, m.wp_hi = 0.717;
  int outside = 0, inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const double P = log_uniform(1e-8, 1e-2), Q = log_uniform(1e-9, 1e-1), rho = 1.0, w = log_uniform(1e-4, 1.9);
    const double I = m.d * shear_rate_from_stress(Q, rho, 1 / w) / std::sqrt(P / m.rho_p);
    if (std::abs(I / m.wp_lo - 1) < 1e-9 || std::abs(I / m.wp_hi - 1) < 1e-9) continue;  // on a bound
    const bool expected = I < m.wp_lo || I > m.wp_hi;
    EXPECT_EQ(m.ill_posed<double>({Q, rho, P}, w), expected) << "I = " << I;
    (expected ? outside : inside) += 1;
  }
  EXPECT_GT(outside, 1000);
  EXPECT_GT(inside, 1000);
}

// clip_omega is clip_tau on omega = 1/tau: the same code for every tau, the bounds included, and
// the clipped omega the reciprocal of the clipped tau.
TEST(RelaxationBounds, ClipInOmegaIsClipInTau) {
  std::mt19937_64 rng(3);
  const double tau_min = 0.52, tau_max = 1143.0;
  std::vector<double> taus = {tau_min,     tau_max, 0.5000001, 1e300, std::numeric_limits<double>::infinity(),
                              std::nan("")};
  for (int k = 0; k < 10000; ++k)
    taus.push_back(0.5 + std::exp(std::uniform_real_distribution<double>(std::log(1e-4), std::log(1e5))(rng)));
  for (const double tau : taus) {
    int ct = -1, cw = -1;
    const double t = clip_tau(tau, tau_min, tau_max, ct);
    const double w = clip_omega(1 / tau, 1 / tau_max, 1 / tau_min, cw);
    const bool on_bound = std::abs(tau / tau_min - 1) < 1e-15 || std::abs(tau / tau_max - 1) < 1e-15;
    if (!on_bound) {
      EXPECT_EQ(cw, ct) << "tau " << tau;
    }
    EXPECT_NEAR(w * t, 1.0, 1e-15) << "tau " << tau;
  }
}

}  // namespace
}  // namespace lbm
