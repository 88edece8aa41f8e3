// The bulk mode: a standing sound wave rho = 1 + A cos(k x) on a periodic line decays as
// exp(-Gamma t) with Gamma = (k^2 / 2) [(4/3) nu + zeta / rho] (Landau & Lifshitz, Fluid Mechanics
// section 79). Plain TRT has zeta = (2/3) rho nu, so Gamma = nu k^2; with the bulk mode relaxed
// apart (KernelParams::tau_bulk = tau_b, collision/cell_collision.hpp) zeta = (2/3) rho c_s^2
// (min(tau, tau_b) - 1/2). The measured rate is checked against both within 1 %, over ten periods, sampled
// at whole periods of the damped frequency omega = sqrt(c_s^2 k^2 - Gamma^2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/lattice_solver.hpp"

namespace lbm {
namespace {

constexpr double kA = 1e-4;

template <Real T>
struct SoundWave {
  int L;
  double k;
  LatticeSolver<T, TRT, Newtonian> solver;

  SoundWave(int length, double tau, double tau_bulk)
      : L(length),
        k(2 * std::numbers::pi / length),
        solver(setup(length, tau_bulk), TRT{}, Newtonian{(tau - 0.5) / 3}) {
    solver.initialise([&](int x, int, int) { return Macro{1.0 + kA * std::cos(k * x), 0.0, 0.0, 0.0}; });
  }
  static SolverSetup setup(int length, double tau_bulk) {
    SolverSetup s;
    s.grid = {length, 1, 1};
    s.kernel.bounds = {0.5 + 1e-9, 1e9, 1e-12};
    s.kernel.tau_bulk = tau_bulk;
    return s;
  }
  /// Projection of rho - 1 on cos(k x).
  double amplitude() const {
    double a = 0;
    for (int x = 0; x < L; ++x) a += (solver.macro(x, 0, 0).rho - 1.0) * std::cos(k * x);
    return 2 * a / L;
  }
};

template <Real T>
void decay(double tau, double tau_bulk, double tol) {
  const int L = 128;
  SoundWave<T> w(L, tau, tau_bulk);
  const double nu = (tau - 0.5) / 3, cs2 = 1.0 / 3;
  const double zeta = tau_bulk > 0 ? (2.0 / 3.0) * cs2 * (std::min(tau, tau_bulk) - 0.5) : (2.0 / 3.0) * nu;
  const double gamma = 0.5 * w.k * w.k * (4.0 / 3.0 * nu + zeta);
  const double period = 2 * std::numbers::pi / std::sqrt(cs2 * w.k * w.k - gamma * gamma);
  const long t0 = std::lround(2 * period), t1 = std::lround(12 * period);
  w.solver.run(t0);
  const double a0 = w.amplitude();
  w.solver.run(t1 - t0);
  const double a1 = w.amplitude();
  const double rate = std::log(a0 / a1) / double(t1 - t0);
  const double rel = std::abs(rate / gamma - 1);
  std::printf("%s tau = %-5g tau_bulk = %-4g decay rate %.6e, theory %.6e, relative difference %.2e\n",
              precision_name<T>(), tau, tau_bulk, rate, gamma, rel);
  EXPECT_LT(rel, tol) << "sound wave at tau = " << tau << ", tau_bulk = " << tau_bulk << ": rate " << rate << " vs "
                      << gamma;
}

TEST(SoundWave, PlainTrtDecaysAtNuKSquared) {
  decay<double>(0.6, 0, 0.01);
  decay<double>(0.8, 0, 0.01);
}

TEST(SoundWave, BulkModeRelaxedApart) {
  decay<double>(1.5, 1.0, 0.01);
  decay<double>(2.0, 1.0, 0.01);
  decay<double>(1.5, 0.7, 0.01);
  decay<float>(1.5, 1.0, 0.01);
}

TEST(SoundWave, BulkTimeAboveTauChangesNothing) { decay<double>(0.6, 1.0, 0.01); }

// tau_bulk = tau+ is plain TRT: the same populations to round-off.
TEST(SoundWave, BulkTimeEqualToTauIsPlainTrt) {
  SoundWave<double> a(64, 0.8, 0), b(64, 0.8, 0.8);
  a.solver.run(500), b.solver.run(500);
  double diff = 0;
  for (int x = 0; x < 64; ++x)
    diff = std::max(diff, std::abs(a.solver.macro(x, 0, 0).rho - b.solver.macro(x, 0, 0).rho));
  EXPECT_LT(diff, 1e-15);
}

}  // namespace
}  // namespace lbm
