// Free-surface model: gas costs nothing. The sweeps visit only the active rows around the
// liquid, so (1) the same collapsing column in a box four times longer and twice as tall gives
// bit-identical fields, and (2) the cells visited per step follow the liquid, not the box. Quick.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/free_surface_solver.hpp"

namespace lbm {
namespace {

using Solver = FreeSurfaceSolver<double, TRT, Newtonian>;

Solver column_in_box(int nx, int ny) {
  SolverSetup setup;
  setup.grid = {nx, ny, 1};
  setup.walls = {plane_wall(Vec3(0.5, 0, 0), Vec3(1, 0, 0)), plane_wall(Vec3(nx - 1.5, 0, 0), Vec3(-1, 0, 0)),
                 plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0)), plane_wall(Vec3(0, ny - 1.5, 0), Vec3(0, -1, 0))};
  setup.wall_scheme = WallScheme::kHalfWay;
  setup.kernel.ay = -1e-4;
  setup.kernel.bounds = {0.5 + 1e-6, 1e6, 1e-12};
  Solver s(setup, TRT{}, Newtonian{0.02});
  s.initialise([](int x, int y, int) {
    const double f = std::clamp(12.5 - (x - 0.5), 0.0, 1.0) * std::clamp(20.5 - (y - 0.5), 0.0, 1.0);
    return LiquidState{f, std::exp(3e-4 * std::max(0.0, 20.5 - y)), 0, 0, 0};
  });
  return s;
}

int front_cells(const Solver& s) {
  double row = 0;
  for (int x = 0; x < s.grid().nx; ++x) row += s.surface().fill[std::size_t(s.grid().index(x, 1, 0))];
  return int(row);
}

TEST(FreeSurface, GasFarFromTheLiquidIsNeverTouched) {
  Solver small = column_in_box(60, 32), big = column_in_box(240, 64);
  index_t most_active = 0;
  for (int k = 0; k < 600; ++k) {
    small.step(), big.step();
    most_active = std::max(most_active, big.active_cells());
  }
  // The surge has not reached the small box's far wall: both boxes hold the same flow, bit for bit.
  ASSERT_LT(front_cells(small), 50);
  long differ = 0, liquid = 0;
  for (int y = 0; y < 31; ++y)
    for (int x = 0; x < 59; ++x) {
      const index_t a = small.grid().index(x, y, 0), b = big.grid().index(x, y, 0);
      liquid += small.flags().is_liquid(a);
      differ += small.flags()[a] != big.flags()[b] || small.mass(a) != big.mass(b);
    }
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(small.total_mass(), big.total_mass());
  std::printf("column in a 240 x 64 box: %ld liquid cells, at most %ld cells visited per step (box %ld)\n", liquid,
              long(most_active), long(big.grid().size()));
  EXPECT_LT(most_active, big.grid().size() / 4);
}

}  // namespace
}  // namespace lbm
