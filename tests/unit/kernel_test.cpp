// Invariants of the reference stream-collide kernel on random states.
#include <gtest/gtest.h>

#include <omp.h>

#include <random>

#include "lbm/rheology/mu_i.hpp"
#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/lattice_solver.hpp"

namespace lbm {
namespace {
using L = D3Q19;

template <class Rheology, class Collision>
LatticeSolver<double, Collision, Rheology> random_box(Collision c, Rheology r, unsigned seed) {
  SolverSetup s;
  s.grid = {7, 6, 5};
  s.kernel.ax = 1e-5, s.kernel.ay = -2e-5, s.kernel.az = 3e-6;
  s.kernel.bounds = {0.51, 50.0, 1e-8};
  LatticeSolver<double, Collision, Rheology> solver(s, c, r);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.02, 0.02), d(-0.01, 0.01);
  solver.initialise([&](int, int, int) { return Macro{1.0 + d(rng), u(rng), u(rng), u(rng)}; });
  auto& f = solver.populations();
  for (index_t n = 0; n < s.grid.size(); ++n)
    for (int i = 1; i < L::Q; ++i) f(n, i) += 1e-4 * d(rng);
  return solver;
}

template <class Solver>
std::array<double, 4> totals(const Solver& s) {
  std::array<double, 4> t{};
  for (index_t n = 0; n < s.grid().size(); ++n) {
    for (int i = 0; i < L::Q; ++i) {
      const double v = s.populations()(n, i);
      t[0] += v, t[1] += v * L::c[i][0], t[2] += v * L::c[i][1], t[3] += v * L::c[i][2];
    }
  }
  return t;
}

// omega- from omega+ keeps the TRT product Lambda = (tau+ - 1/2)(tau- - 1/2) over the whole tau
// range of a grain law; BGK's omega- is omega+.
TEST(Kernel, TrtOmegaMinusKeepsLambda) {
  const TRT trt;
  for (double tau = 0.500001; tau < 1e5; tau *= 1.37) {
    const double wp = 1 / tau, wm = trt.omega_minus(wp);
    // 2 - omega+ = 2 (tau+ - 1/2) / tau+ carries the rounding of omega+ relative to tau+ - 1/2, and
    // the check's own 1/omega- - 1/2 = Lambda / (tau+ - 1/2) that of omega-: the bound grows at
    // either end of the range (4e-10 at tau+ = 0.500001, 1e-11 at tau+ = 1e4).
    const double a = tau - 0.5, bound = 4e-16 * (1 / a + a / trt.magic) + 1e-14;
    EXPECT_NEAR(a * (1 / wm - 0.5) / trt.magic, 1.0, bound) << "tau+ " << tau;
  }
  EXPECT_EQ(BGK{}.omega_minus(0.7), 0.7);
}

TEST(Kernel, ConservesMassAndAddsTheForceToMomentum) {
  MuI m;
  m.d = 2, m.rho_p = 1 / 0.6;
  auto s = random_box(TRT{}, m, 1);
  const auto before = totals(s);
  const double mass = s.total_mass();
  s.step();
  const auto after = totals(s);
  EXPECT_NEAR(after[0], before[0], 1e-14) << "mass";
  EXPECT_NEAR(s.total_mass(), mass, 1e-13);
  // Periodic box: momentum changes by the total force sum_x rho(x) a.
  const double force_x = mass * 1e-5, force_y = mass * -2e-5, force_z = mass * 3e-6;
  EXPECT_NEAR(after[1] - before[1], force_x, 1e-14);
  EXPECT_NEAR(after[2] - before[2], force_y, 1e-14);
  EXPECT_NEAR(after[3] - before[3], force_z, 1e-14);
  EXPECT_GT(s.clips().updated, 0);
}

TEST(Kernel, TrtWithLambdaEqualToBgkIsBgk) {
  // TRT reduces to BGK when Lambda = (tau - 1/2)^2.
  const double tau = 0.9;
  TRT trt;
  trt.magic = (tau - 0.5) * (tau - 0.5);
  auto a = random_box(trt, Newtonian{(tau - 0.5) / 3}, 5);
  auto b = random_box(BGK{}, Newtonian{(tau - 0.5) / 3}, 5);
  a.run(3), b.run(3);
  double worst = 0;
  for (index_t n = 0; n < a.grid().size(); ++n)
    for (int i = 0; i < L::Q; ++i) worst = std::max(worst, std::abs(a.populations()(n, i) - b.populations()(n, i)));
  EXPECT_LT(worst, 1e-16) << "TRT(Lambda = (tau-1/2)^2) vs BGK differ by " << worst;
}

TEST(Kernel, FloatTracksDouble) {
  MuI m;
  m.d = 2, m.rho_p = 1 / 0.6;
  SolverSetup s;
  s.grid = {8, 8, 8};
  s.kernel.ay = -1e-5;
  s.kernel.bounds = {0.51, 50.0, 1e-8};
  LatticeSolver<double, TRT, MuI> d(s, TRT{}, m);
  LatticeSolver<float, TRT, MuI> f(s, TRT{}, m);
  auto init = [](int x, int y, int z) {
    return Macro{1.0 + 1e-3 * std::sin(0.7 * x + 0.3 * z), 0.01 * std::sin(0.9 * y), 0.005 * std::cos(0.4 * x), 0.0};
  };
  d.initialise(init), f.initialise(init);
  d.run(50), f.run(50);
  double worst = 0;
  for (index_t n = 0; n < s.grid.size(); ++n) worst = std::max(worst, std::abs(d.macro(n).ux - f.macro(n).ux));
  EXPECT_LT(worst, 1e-6) << "float and double velocities differ by " << worst << " after 50 steps";
}

TEST(Kernel, ResultDoesNotDependOnTheThreadCount) {
  // A curved moving wall, gravity and mu(I): every path of the step, bit for bit with 1 and 2 threads.
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    SolverSetup s;
    s.grid = {24, 24, 10};
    const Vec3 c(11.6, 11.3, 0);
    s.walls = {cylinder_inner_wall(c, 10.4, rotating_about_z(c, 1e-3))};
    s.kernel.ay = -1e-4;
    s.kernel.bounds = {0.51, 500.0, 1e-8};
    MuI m;
    m.d = 1, m.rho_p = 1 / 0.6;
    LatticeSolver<double, TRT, MuI> solver(s, TRT{}, m);
    solver.initialise([&](int, int y, int) { return Macro{std::exp(3e-4 * (c.y() - y)), 0, 0, 0}; });
    solver.run(40);
    std::vector<double> out;
    for (index_t n = 0; n < s.grid.size(); ++n)
      for (int i = 0; i < L::Q; ++i) out.push_back(solver.populations()(n, i));
    return out;
  };
  const int saved = omp_get_max_threads();
  const auto one = run(1), two = run(2);
  omp_set_num_threads(saved);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < one.size(); ++k) differ += one[k] != two[k];
  EXPECT_EQ(differ, 0u) << differ << " of " << one.size() << " populations differ between 1 and 2 threads";
}

}  // namespace
}  // namespace lbm
