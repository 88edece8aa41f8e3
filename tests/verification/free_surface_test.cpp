// Free-surface model (issue: grains under air as void): mass is conserved to round-off over 1e5
// steps in a sloshing tank and in a rotating half-filled drum.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/free_surface_solver.hpp"
#include "verification/channel.hpp"
#include "verification/cylinder.hpp"

namespace lbm {
namespace {

template <Real T>
double sloshing_tank_drift(long steps) {
  SolverSetup setup;
  setup.grid = {34, 34, 1};
  setup.walls = {plane_wall(Vec3(0.5, 0, 0), Vec3(1, 0, 0)), plane_wall(Vec3(32.5, 0, 0), Vec3(-1, 0, 0)),
                 plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0)), plane_wall(Vec3(0, 32.5, 0), Vec3(0, -1, 0))};
  setup.wall_scheme = WallScheme::kHalfWay;
  setup.kernel.ay = -1e-4;
  setup.kernel.bounds = {0.5 + 1e-6, 1e6, 1e-12};
  FreeSurfaceSolver<T, TRT, Newtonian> s(setup, TRT{}, Newtonian{0.02});
  s.initialise([&](int x, int y, int) {
    return LiquidState{testing::fill_below(y, 12.0 + 0.4 * (x - 16.5)), 1.0, 0, 0, 0};
  });
  const double m0 = s.total_mass();
  long conversions = 0;
  for (long k = 0; k < steps; ++k) {
    s.step();
    conversions += s.conversions().to_fluid + s.conversions().to_gas;
  }
  EXPECT_TRUE(s.all_finite());
  const double drift = std::abs(s.total_mass() - m0) / m0;
  std::printf("%s sloshing tank: %ld steps, %ld conversions, relative mass drift %.3e\n", precision_name<T>(), steps,
              conversions, drift);
  EXPECT_GT(conversions, 100) << "the surface should move";
  return drift;
}

template <Real T>
double rotating_half_drum_drift(long steps) {
  const double R = 15.5;
  SolverSetup setup;
  setup.grid = testing::disc_grid(R);
  const Vec3 c = testing::disc_centre(setup.grid);
  setup.walls = {cylinder_inner_wall(c, R, rotating_about_z(c, 0.01 / R))};
  setup.kernel.ay = -1e-4;
  setup.kernel.bounds = {0.5 + 1e-6, 1e6, 1e-12};
  FreeSurfaceSolver<T, TRT, Newtonian> s(setup, TRT{}, Newtonian{0.05});
  s.initialise([&](int, int y, int) { return LiquidState{testing::fill_below(y, c.y()), 1.0, 0, 0, 0}; });
  const double m0 = s.total_mass();
  s.run(steps);
  EXPECT_TRUE(s.all_finite());
  const double drift = std::abs(s.total_mass() - m0) / m0;
  std::printf("%s rotating half-filled drum: %ld steps, relative mass drift %.3e\n", precision_name<T>(), steps, drift);
  return drift;
}

TEST(FreeSurface, MassIsConservedDouble) {
  EXPECT_LT(sloshing_tank_drift<double>(100000), 1e-12);
  EXPECT_LT(rotating_half_drum_drift<double>(100000), 1e-12);
}

static long kFloatSteps = std::getenv("FS_STEPS") ? std::atol(std::getenv("FS_STEPS")) : 100000;
TEST(FreeSurface, MassIsConservedFloat) {
  EXPECT_LT(sloshing_tank_drift<float>(kFloatSteps), 1e-6);
  EXPECT_LT(rotating_half_drum_drift<float>(kFloatSteps), 1e-6);
}

}  // namespace
}  // namespace lbm
