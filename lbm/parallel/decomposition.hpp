/// \brief The Cartesian block decomposition of the lattice box over MPI ranks.
///
/// The box is cut along y and z (x stays whole: it is the row direction the kernels vectorise
/// and the active ranges follow). Each rank owns a block and holds it with `halo` layers of its
/// neighbours' cells on every cut side, wrapped periodically as the serial box is (walls are
/// flagged cells, so a wall side needs nothing special). The halo is wide enough that one whole
/// time step of the model computes every owned cell exactly as the serial run does (the
/// redundant-halo scheme, parallel/distributed.hpp): no cell's update on one rank is sent to
/// another rank, and there is one exchange per step.
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "lbm/core/error.hpp"
#include "lbm/field/grid.hpp"

namespace lbm::parallel {

struct Block {
  std::array<int, 3> dims{1, 1, 1};    ///< ranks along x, y, z
  std::array<int, 3> coords{0, 0, 0};  ///< this rank's position in the rank grid
  std::array<int, 3> owned_lo{};       ///< first owned cell (global)
  std::array<int, 3> owned_n{};        ///< owned cells per axis
  std::array<int, 3> halo{};           ///< halo layers per side (0 on an axis that is not cut)
  int width = 0;                       ///< the halo width asked for (the layers of a cut axis)
  /// Per axis, the first cell of each block and the end (dims + 1 entries): where the box is cut.
  std::array<std::vector<int>, 3> cuts;
  Grid global;

  /// Global coordinates of local cell (0, 0, 0).
  std::array<int, 3> origin() const { return {owned_lo[0] - halo[0], owned_lo[1] - halo[1], owned_lo[2] - halo[2]}; }
  /// The local box: the owned block and its halo.
  Grid local() const { return Grid{owned_n[0] + 2 * halo[0], owned_n[1] + 2 * halo[1], owned_n[2] + 2 * halo[2]}; }
  /// Global coordinates of local cell (x, y, z), wrapped into the global box (a halo cell
  /// across the box's periodic edge is the cell on the other side).
  std::array<int, 3> global_cell(int x, int y, int z) const {
    const auto o = origin();
    return {Grid::wrap(x + o[0], global.nx), Grid::wrap(y + o[1], global.ny), Grid::wrap(z + o[2], global.nz)};
  }
  /// The global index of local cell index n (-1 stays -1: no cell).
  index_t global_index(index_t n) const {
    if (n < 0) return -1;
    const auto [x, y, z] = local().coords(n);
    const auto [gx, gy, gz] = global_cell(x, y, z);
    return global.index(gx, gy, gz);
  }
  bool cut(int axis) const { return dims[std::size_t(axis)] > 1; }
  bool whole() const { return dims[0] * dims[1] * dims[2] == 1; }
  /// True if local cell (x, y, z) is owned by this rank.
  bool owns(int x, int y, int z) const {
    const int l[3] = {x, y, z};
    for (int a = 0; a < 3; ++a)
      if (l[a] < halo[std::size_t(a)] || l[a] >= halo[std::size_t(a)] + owned_n[std::size_t(a)]) return false;
    return true;
  }
  /// Rank of the block at rank-grid position c (wrapped periodically).
  int rank_of(std::array<int, 3> c) const {
    for (int a = 0; a < 3; ++a) c[std::size_t(a)] = Grid::wrap(c[std::size_t(a)], dims[std::size_t(a)]);
    return c[0] + dims[0] * (c[1] + dims[1] * c[2]);
  }
  /// Rank of the neighbour one block along `axis` in direction `side` (-1 or +1).
  int neighbour(int axis, int side) const {
    std::array<int, 3> c = coords;
    c[std::size_t(axis)] += side;
    return rank_of(c);
  }
};

/// First cell and number of cells of part k of n cells split into p near-equal parts.
inline void split(int n, int p, int k, int& first, int& count) {
  const int base = n / p, extra = n % p;
  count = base + (k < extra ? 1 : 0);
  first = k * base + (k < extra ? k : extra);
}

/// Cuts of n cells into p blocks of equal work: `weight[i]` is the work of layer i (empty: equal
/// layers), every block at least `min_cells` thick. The drum's work follows its liquid (the
/// active rows), so the y cuts of a drum are weighted by the liquid of each layer: cut evenly, a
/// third-full drum left the upper blocks with gas only, and 2 ranks ran slower than one.
inline std::vector<int> balanced_cuts(int n, int p, const std::vector<double>& weight, int min_cells) {
  std::vector<int> cuts(std::size_t(p) + 1, 0);
  cuts[std::size_t(p)] = n;
  if (weight.empty()) {
    for (int k = 0; k < p; ++k) {
      int first = 0, count = 0;
      split(n, p, k, first, count);
      cuts[std::size_t(k)] = first;
    }
    return cuts;
  }
  double total = 0;
  for (double w : weight) total += w;
  double acc = 0;
  int i = 0;
  for (int k = 1; k < p; ++k) {
    const double target = total * k / p;
    while (i < n && acc + weight[std::size_t(i)] <= target) acc += weight[std::size_t(i++)];
    // Room for this block and every later one.
    cuts[std::size_t(k)] = std::clamp(i, cuts[std::size_t(k) - 1] + min_cells, n - (p - k) * min_cells);
  }
  return cuts;
}

/// The block of `rank` among `ranks` with rank-grid dims (1, dims_y, dims_z), cut at `cuts`
/// (balanced_cuts; empty: even); every cut axis must leave each block at least `halo` cells (its
/// halo comes from its direct neighbours).
inline Block make_block(const Grid& global, std::array<int, 3> dims, int rank, int halo,
                        std::array<std::vector<int>, 3> cuts = {}) {
  if (dims[0] != 1) throw Error("decomposition: the x axis (the row direction) is not cut");
  Block b;
  b.global = global;
  b.dims = dims;
  b.width = halo;
  b.coords = {rank % dims[0], (rank / dims[0]) % dims[1], rank / (dims[0] * dims[1])};
  const int n[3] = {global.nx, global.ny, global.nz};
  for (int a = 0; a < 3; ++a) {
    const std::size_t s = std::size_t(a);
    if (cuts[s].empty()) cuts[s] = balanced_cuts(n[a], dims[s], {}, halo);
    if (cuts[s].size() != std::size_t(dims[s]) + 1 || cuts[s].front() != 0 || cuts[s].back() != n[a])
      throw Error("decomposition: the cuts along " + std::string(1, "xyz"[a]) + " do not span the box");
    b.owned_lo[s] = cuts[s][std::size_t(b.coords[s])];
    b.owned_n[s] = cuts[s][std::size_t(b.coords[s]) + 1] - b.owned_lo[s];
    b.halo[s] = dims[s] > 1 ? halo : 0;
    for (int k = 0; k < dims[s] && dims[s] > 1; ++k)
      if (cuts[s][std::size_t(k) + 1] - cuts[s][std::size_t(k)] < halo)
        throw Error("decomposition: " + std::to_string(dims[s]) + " ranks along " + "xyz"[a] + " leave a block of " +
                    std::to_string(cuts[s][std::size_t(k) + 1] - cuts[s][std::size_t(k)]) +
                    " cells, fewer than the halo of " + std::to_string(halo) + " (use fewer ranks along this axis)");
  }
  b.cuts = cuts;
  return b;
}

/// Rank-grid dims for `ranks` ranks: the split of y and z whose blocks have the smallest cut
/// surface, among those that leave every block at least `halo` cells. Throws if none does.
inline std::array<int, 3> choose_dims(const Grid& global, int ranks, int halo) {
  std::array<int, 3> best{0, 0, 0};
  double best_surface = 0;
  for (int py = 1; py <= ranks; ++py) {
    if (ranks % py) continue;
    const int pz = ranks / py;
    if ((py > 1 && global.ny / py < halo) || (pz > 1 && global.nz / pz < halo)) continue;
    // Cut faces per rank: a cut axis has two faces of the block's cross-section.
    const double by = double(global.ny) / py, bz = double(global.nz) / pz;
    const double surface = (py > 1 ? 2.0 * global.nx * bz : 0.0) + (pz > 1 ? 2.0 * global.nx * by : 0.0);
    if (best[0] == 0 || surface < best_surface) best = {1, py, pz}, best_surface = surface;
  }
  if (best[0] == 0)
    throw Error("decomposition: " + std::to_string(ranks) + " ranks cannot cut a " + std::to_string(global.nx) + "x" +
                std::to_string(global.ny) + "x" + std::to_string(global.nz) + " box into blocks of at least " +
                std::to_string(halo) + " cells along y and z (run on fewer ranks)");
  return best;
}

}  // namespace lbm::parallel
