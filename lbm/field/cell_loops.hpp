/// \brief The cell loops of the non-local sweeps (free surface, diagnostics): every cell of the
/// box, OpenMP over (z, y) rows with a static schedule (the first-touch order), and the 18
/// neighbours of a cell, wrapped periodically. The body only writes its own cell, so the result
/// does not depend on the number of threads.
#pragma once

#include <cstddef>
#include <vector>

#include "lbm/field/active_rows.hpp"
#include "lbm/field/grid.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

/// fn(n, x, y, z) for every cell.
template <class Fn>
void for_each_cell(const Grid& g, Fn&& fn) {
#pragma omp parallel for collapse(2) schedule(static) if (g.size() > 4096)
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) fn(g.index(x, y, z), x, y, z);
}

/// fn(n, x, y, z) for every cell inside the active ranges (the free-surface sweeps).
template <class Fn>
void for_each_cell(const Grid& g, const ActiveRows& rows, Fn&& fn) {
#pragma omp parallel for schedule(static) if (g.size() > 4096)
  for (int r = 0; r < rows.rows(); ++r) {
    const int y = r % g.ny, z = r / g.ny;
    for (int x = rows.lo(r); x <= rows.hi(r); ++x) fn(g.index(x, y, z), x, y, z);
  }
}

/// fn(n) for every cell of `list`, in parallel when it has more than `serial_below` cells (each
/// call writes only its own cell; a heavy body pays for the threads' start-up at fewer cells).
template <class Fn>
void for_each_listed(const std::vector<index_t>& list, Fn&& fn, std::ptrdiff_t serial_below = 2048) {
  const auto count = static_cast<std::ptrdiff_t>(list.size());
#pragma omp parallel for schedule(static) if (count > serial_below)
  for (std::ptrdiff_t k = 0; k < count; ++k) fn(list[std::size_t(k)]);
}

/// The cells x + c_i of the 19 directions of D3Q19 (nb[0] is the cell itself), wrapped
/// periodically: the wrapped coordinates x - 1, x, x + 1 (and y, z) once, no division per
/// neighbour.
inline void neighbour_indices(const Grid& g, int x, int y, int z, index_t (&nb)[D3Q19::Q]) {
  const index_t xs[3] = {Grid::wrap_near(x - 1, g.nx), x, Grid::wrap_near(x + 1, g.nx)};
  const index_t ys[3] = {index_t(g.nx) * Grid::wrap_near(y - 1, g.ny), index_t(g.nx) * y,
                         index_t(g.nx) * Grid::wrap_near(y + 1, g.ny)};
  const index_t plane = index_t(g.nx) * g.ny;
  const index_t zs[3] = {plane * Grid::wrap_near(z - 1, g.nz), plane * z, plane * Grid::wrap_near(z + 1, g.nz)};
  for (int i = 0; i < D3Q19::Q; ++i) {
    const auto& c = D3Q19::c[i];
    nb[i] = xs[c[0] + 1] + ys[c[1] + 1] + zs[c[2] + 1];
  }
}

/// fn(i, neighbour index) for the 18 moving directions of D3Q19. A box one cell thick along an
/// axis (a 2D or 1D lattice) wraps some directions back onto the cell itself; those are skipped:
/// a cell is not its own neighbour (an isolated interface cell of a 2D box would otherwise count
/// itself as liquid and never empty).
template <class Fn>
void for_each_neighbour(const Grid& g, int x, int y, int z, Fn&& fn) {
  index_t nb[D3Q19::Q];
  neighbour_indices(g, x, y, z, nb);
  for (int i = 1; i < D3Q19::Q; ++i)
    if (nb[i] != nb[0]) fn(i, nb[i]);
}

}  // namespace lbm
