// Wall links built from signed-distance functions, and the wall sweep's mass bookkeeping.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lbm/boundary/link_list.hpp"
#include "lbm/boundary/wall_sweep.hpp"
#include "lbm/geometry/sdf.hpp"

namespace lbm {
namespace {
using L = D3Q19;

TEST(Links, PlaneHalfWayHasQHalf) {
  const Grid g{4, 6, 3};
  FlagField flags(g);
  const Walls walls{plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0)), plane_wall(Vec3(0, 4.5, 0), Vec3(0, -1, 0))};
  flag_walls(walls, flags);
  const LinkList links = build_links(walls, flags, WallScheme::kBouzidi);
  // Each cell next to a wall has 5 links into it (one axis, four diagonals).
  EXPECT_EQ(links.size(), std::size_t(2 * 4 * 3 * 5));
  for (const auto& l : links.links) EXPECT_NEAR(l.q, 0.5, 1e-14) << "q of a link to a half-way plane";
  EXPECT_EQ(links.fallbacks, 0);
}

TEST(Links, CylinderDistanceMatchesTheCircle) {
  const Grid g{24, 24, 1};
  FlagField flags(g);
  const Vec3 c(11.3, 11.7, 0);
  const double R = 9.1;
  const Walls walls{cylinder_inner_wall(c, R, rotating_about_z(c, 0.01))};
  flag_walls(walls, flags);
  const LinkList links = build_links(walls, flags, WallScheme::kBouzidi);
  ASSERT_GT(links.size(), 100u);
  double worst = 0;
  for (std::size_t k = 0; k < links.cells.size(); ++k) {
    const auto [x, y, z] = g.coords(links.cells[k]);
    for (index_t l = links.offsets[k]; l < links.offsets[k + 1]; ++l) {
      const WallLink& w = links.links[std::size_t(l)];
      const Vec3 p = Vec3(x, y, z) + w.q * Vec3(L::c[w.dir][0], L::c[w.dir][1], L::c[w.dir][2]);
      worst = std::max(worst, std::abs(std::hypot(p.x() - c.x(), p.y() - c.y()) - R));
      // The wall velocity is tangential: c_i . u_w with u_w = omega e_z x r.
      const Vec3 r = p - c;
      const int i = L::opposite(w.dir);
      EXPECT_NEAR(w.cu_wall, 0.01 * (-r.y() * L::c[i][0] + r.x() * L::c[i][1]), 1e-12);
    }
  }
  EXPECT_LT(worst, 1e-12) << "cut points off the circle by " << worst;
}

TEST(WallSweep, ReportsTheNetMassOfTheWallsAndTheStepConservesIt) {
  const Grid g{20, 20, 3};
  FlagField flags(g);
  const Vec3 c(9.4, 9.6, 0);
  const Walls walls{cylinder_inner_wall(c, 8.3, rotating_about_z(c, 0.02))};
  flag_walls(walls, flags);
  const LinkList links = build_links(walls, flags, WallScheme::kBouzidi);
  PdfField<double> f(g);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(-1e-3, 1e-3);
  for (index_t n = 0; n < g.size(); ++n)
    for (int i = 0; i < L::Q; ++i) f(n, i) = noise(rng);
  const PdfField<double> before = f;
  std::vector<double> imbalance;
  const double accel[3] = {0, -1e-4, 0};
  const double net = apply_walls(links, f, 1.0, accel, imbalance);
  double expected = 0;
  for (std::size_t k = 0; k < links.cells.size(); ++k) {
    double cell = 0;
    for (index_t l = links.offsets[k]; l < links.offsets[k + 1]; ++l) {
      const WallLink& w = links.links[std::size_t(l)];
      cell += f(w.wall_cell, L::opposite(w.dir)) - before(links.cells[k], w.dir);
    }
    EXPECT_NEAR(imbalance[k], cell, 1e-18) << "boundary cell " << k;
    expected += cell;
  }
  EXPECT_NEAR(net, expected, 1e-16);
  EXPECT_GT(std::abs(net), 1e-6) << "a random state should not balance by itself";
}

}  // namespace
}  // namespace lbm
