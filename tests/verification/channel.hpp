/// Helpers shared by the verification tests: channels between two flat walls along y, profiles
/// and error norms. A channel of `h_cells` fluid cells has wall cells at y = 0 and y = h_cells + 1
/// and its walls half-way, at y = 1/2 and y = h_cells + 1/2; y_c is the centre line.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "lbm/geometry/sdf.hpp"
#include "lbm/solver/lattice_solver.hpp"

namespace lbm::testing {

inline SolverSetup channel_setup(int h_cells, double u_bottom = 0.0, double u_top = 0.0, int nx = 1) {
  SolverSetup s;
  s.grid = {nx, h_cells + 2, 1};
  const double top = h_cells + 0.5;
  s.walls.push_back(plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0), [=](const Vec3&) { return Vec3(u_bottom, 0, 0); }));
  s.walls.push_back(plane_wall(Vec3(0, top, 0), Vec3(0, -1, 0), [=](const Vec3&) { return Vec3(u_top, 0, 0); }));
  s.wall_scheme = WallScheme::kHalfWay;
  return s;
}

/// Fill of the cell centred at y under a flat surface at height ys: its share of [y - 1/2, y + 1/2].
inline double fill_below(double y, double ys) { return std::clamp(ys - (y - 0.5), 0.0, 1.0); }

/// Distance of cell centre y from the channel centre line.
inline double channel_y(int y, int h_cells) { return y - 0.5 * (h_cells + 1); }

template <class Solver>
std::vector<double> profile_ux(const Solver& s, int h_cells) {
  std::vector<double> u;
  for (int y = 1; y <= h_cells; ++y) u.push_back(s.macro(0, y, 0).ux);
  return u;
}

inline double rel_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) num += (a[i] - b[i]) * (a[i] - b[i]), den += b[i] * b[i];
  return std::sqrt(num / den);
}

inline double max_rel_change(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    num = std::max(num, std::abs(a[i] - b[i])), den = std::max(den, std::abs(b[i]));
  return den > 0 ? num / den : num;
}

/// Runs in chunks of `chunk` steps until the profile changes by less than `tol` (relative, max
/// norm) over one chunk, or `max_steps` is reached. Returns the steps taken.
template <class Solver>
long run_to_steady(Solver& s, int h_cells, double tol, long chunk, long max_steps) {
  auto prev = profile_ux(s, h_cells);
  long steps = 0;
  while (steps < max_steps) {
    s.run(chunk);
    steps += chunk;
    auto now = profile_ux(s, h_cells);
    if (max_rel_change(now, prev) < tol) break;
    prev = std::move(now);
  }
  return steps;
}

}  // namespace lbm::testing
