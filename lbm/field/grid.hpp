/// \brief The lattice box: extents, linear cell index and periodic neighbour lookup.
///
/// Cell (x, y, z) has its centre at lattice coordinates (x, y, z) and linear index
/// x + nx (y + ny z). Index arithmetic wraps periodically on every axis; a non-periodic side is
/// made by flagging its outer cell layer as wall (see boundary/).
#pragma once

#include <array>

#include "lbm/core/types.hpp"

namespace lbm {

struct Grid {
  int nx = 1, ny = 1, nz = 1;

  index_t size() const { return index_t(nx) * ny * nz; }
  index_t index(int x, int y, int z) const { return x + index_t(nx) * (y + index_t(ny) * z); }
  std::array<int, 3> coords(index_t n) const {
    const int x = int(n % nx);
    const int y = int((n / nx) % ny);
    const int z = int(n / (index_t(nx) * ny));
    return {x, y, z};
  }
  static int wrap(int a, int n) { return ((a % n) + n) % n; }
  /// a in [-n, 2n) wrapped into [0, n) without a division (a cell plus a lattice offset).
  static int wrap_near(int a, int n) { return a < 0 ? a + n : (a >= n ? a - n : a); }
  /// Index of the cell at (x, y, z) + (dx, dy, dz), wrapped periodically; |d| <= the box (a
  /// lattice offset).
  index_t neighbour(int x, int y, int z, int dx, int dy, int dz) const {
    return index(wrap_near(x + dx, nx), wrap_near(y + dy, ny), wrap_near(z + dz, nz));
  }
};

}  // namespace lbm
