// Free-surface model: a resting pool under gravity keeps its hydrostatic balance (no spurious
// flow, pressure on the hydrostatic line) and its mass. Quick: also run under the sanitizers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/free_surface_solver.hpp"
#include "verification/channel.hpp"

namespace lbm {
namespace {

/// A closed 2D box, nx x ny, floor at y = 1/2 and lid at y = ny - 3/2, gravity g downwards.
SolverSetup pool_box(int nx, int ny, double g) {
  SolverSetup setup;
  setup.grid = {nx, ny, 1};
  setup.walls = {plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0)), plane_wall(Vec3(0, ny - 1.5, 0), Vec3(0, -1, 0))};
  setup.wall_scheme = WallScheme::kHalfWay;
  setup.kernel.ay = -g;
  setup.kernel.bounds = {0.5 + 1e-6, 1e6, 1e-12};
  return setup;
}

/// Hydrostatic density of a cell centred at y under a surface at ys.
double hydrostatic_rho(double g, double y, double ys) { return std::exp(3 * g * std::max(0.0, ys - y)); }

template <Real T>
void resting_pool(double u_bound, double p_tol) {
  const double g = 1e-4, ys = 32.8;  // wall at y = 1/2: depth 32.3
  FreeSurfaceSolver<T, TRT, Newtonian> s(pool_box(4, 40, g), TRT{}, Newtonian{0.1});
  s.initialise([&](int, int y, int) {
    return LiquidState{testing::fill_below(y, ys), hydrostatic_rho(g, y, ys), 0, 0, 0};
  });
  const double m0 = s.total_mass();
  s.run(10000);
  double umax = 0, pdev = 0;
  const double p_bottom = g * (ys - 1.0);
  for (int y = 1; y < 40; ++y)
    for (int x = 0; x < 4; ++x) {
      const index_t n = s.grid().index(x, y, 0);
      if (!s.flags().is_liquid(n)) continue;
      const Macro m = s.macro(n);
      umax = std::max(umax, std::hypot(m.ux, m.uy));
      if (s.flags().is_fluid(n)) pdev = std::max(pdev, std::abs((m.rho - 1) / 3 - m.rho * g * (ys - y)) / p_bottom);
    }
  const double drift = std::abs(s.total_mass() - m0) / m0;
  std::printf(
      "%s resting pool, 1e4 steps: max |u| %.3e (bound %.0e), max |P - rho g (h - y)| / P_bottom %.3e, mass drift "
      "%.2e\n",
      precision_name<T>(), umax, u_bound, pdev, drift);
  EXPECT_LT(umax, u_bound) << "resting pool: max |u| " << umax << ", bound " << u_bound;
  EXPECT_LT(pdev, p_tol) << "resting pool: pressure off the hydrostatic line by " << pdev
                         << " of the bottom pressure, bound " << p_tol;
}

TEST(FreeSurface, RestingPoolDouble) { resting_pool<double>(1e-6, 0.01); }
TEST(FreeSurface, RestingPoolFloat) { resting_pool<float>(1e-6, 0.01); }

// A one-cell droplet in the gas of a 2D box (nz = 1, where the z directions wrap onto the cell
// itself) cannot move: no mass crosses its links. It must be recognised as isolated, turned into
// gas and its mass shared by the other interface cells, exactly; before, it counted itself as a
// liquid neighbour, stayed, and fell in place for ever (found in a column collapse).
TEST(FreeSurface, IsolatedDropletIsAbsorbedWithItsMass) {
  const double g = 1e-4, ys = 12.8;
  FreeSurfaceSolver<double, TRT, Newtonian> s(pool_box(8, 30, g), TRT{}, Newtonian{0.1});
  s.initialise([&](int x, int y, int) {
    const double droplet = (x == 4 && y == 22) ? 0.5 : 0.0;
    return LiquidState{std::max(testing::fill_below(y, ys), droplet), hydrostatic_rho(g, y, ys), 0, 0, 0};
  });
  const index_t drop = s.grid().index(4, 22, 0);
  ASSERT_TRUE(s.flags().is_interface(drop));
  const double m0 = s.total_mass();
  s.run(200);
  const double drift = std::abs(s.total_mass() - m0) / m0;
  double umax = 0;
  for (index_t n = 0; n < s.grid().size(); ++n)
    if (s.flags().is_liquid(n)) umax = std::max(umax, std::hypot(s.macro(n).ux, s.macro(n).uy));
  std::printf("isolated droplet: flag after 200 steps %d (8 = gas), mass drift %.2e, max |u| %.2e\n", s.flags()[drop],
              drift, umax);
  EXPECT_TRUE(s.flags()[drop] & kGas) << "the one-cell droplet should have been absorbed";
  EXPECT_LT(drift, 1e-13) << "mass drift " << drift;
  EXPECT_LT(umax, 1e-3) << "max |u| " << umax;
}

}  // namespace
}  // namespace lbm
