/// \brief The linear indices of the D3Q19 neighbours x + c_i of every cell of one row (y, z) of a
/// periodic grid: the row bases are found once per row, so a cell's 19 neighbours cost one
/// compare-and-add each (the stencil sweeps of the colour-gradient model read them all).
#pragma once

#include "lbm/core/types.hpp"
#include "lbm/field/grid.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

class RowNeighbours {
 public:
  RowNeighbours(const Grid& g, int y, int z) : nx_(g.nx) {
    for (int i = 0; i < D3Q19::Q; ++i) {
      const auto& c = D3Q19::c[i];
      base_[i] = g.index(0, Grid::wrap_near(y + c[1], g.ny), Grid::wrap_near(z + c[2], g.nz));
    }
  }
  /// The first cell (x = 0) of the row (y + c_i[1], z + c_i[2]).
  index_t row(int i) const { return base_[i]; }
  /// All 19 neighbours x + c_i of cell x.
  void of(int x, index_t* out) const {
    for (int i = 0; i < D3Q19::Q; ++i) out[i] = base_[i] + Grid::wrap_near(x + D3Q19::c[i][0], nx_);
  }

 private:
  int nx_;
  index_t base_[D3Q19::Q];
};

}  // namespace lbm
