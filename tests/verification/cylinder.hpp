/// Helpers for the curved-wall verification tests: 2D boxes (nz = 1, periodic along the axis)
/// holding a cylinder or an annulus whose axis is off the lattice symmetry lines, so that the links
/// see a generic spread of wall distances q.
#pragma once

#include <cmath>
#include <functional>

#include "lbm/solver/lattice_solver.hpp"

namespace lbm::testing {

/// Box of side 2 * r_outer + 4 with the axis shifted off the cell centres by (0.137, 0.271).
inline Grid disc_grid(double r_outer) {
  const int n = int(std::ceil(2 * r_outer)) + 4;
  return {n, n, 1};
}
inline Vec3 disc_centre(const Grid& g) { return Vec3(0.5 * (g.nx - 1) + 0.137, 0.5 * (g.ny - 1) + 0.271, 0.0); }

/// Azimuthal velocity u_theta and radius of every fluid cell, passed to `visit(r, u_theta, macro)`.
template <class Solver>
void for_each_fluid_polar(const Solver& s, const Vec3& c,
                          const std::function<void(double, double, const Macro&)>& visit) {
  const Grid& g = s.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const index_t n = g.index(x, y, 0);
      if (!s.flags().is_fluid(n)) continue;
      const Macro m = s.macro(n);
      const double rx = x - c.x(), ry = y - c.y(), r = std::hypot(rx, ry);
      visit(r, (-ry * m.ux + rx * m.uy) / r, m);
    }
}

/// Relative L2 error of u_theta against exact(r) over the fluid cells.
template <class Solver>
double utheta_error(const Solver& s, const Vec3& c, const std::function<double(double)>& exact) {
  double num = 0, den = 0;
  for_each_fluid_polar(s, c, [&](double r, double ut, const Macro&) {
    const double e = exact(r);
    num += (ut - e) * (ut - e), den += e * e;
  });
  return std::sqrt(num / den);
}

}  // namespace lbm::testing
