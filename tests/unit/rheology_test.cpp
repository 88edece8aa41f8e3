// Acceptance 6 of the core solver: the closed-form tau of each rheology against a converged
// iteration of the same stress balance, on random states.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "lbm/rheology/bingham.hpp"
#include "lbm/rheology/mu_i.hpp"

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

}  // namespace
}  // namespace lbm
