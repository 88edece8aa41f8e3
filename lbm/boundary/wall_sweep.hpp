/// \brief The wall sweep: fills, for every boundary link, the population that returns from the
/// wall, from the post-collision populations of the previous step. Runs before stream-collide.
///
/// For a link from fluid cell x (direction j into the wall, returning direction i = opposite(j),
/// second fluid node x_ff = x - c_j), with post-collision populations f* (Bouzidi, Firdaouss &
/// Lallemand, PoF 13 (2001) 3452; Krueger et al. 2017, eq. 11.3x):
///   q <  1/2:  f_i(x) = 2q f*_j(x) + (1 - 2q) f*_j(x_ff)              + 6 w_j rho_w (c_i.u_w)
///   q >= 1/2:  f_i(x) = f*_j(x)/(2q) + (2q - 1)/(2q) f*_i(x)          + 6 w_j rho_w (c_i.u_w) / (2q)
///   q <  1/2 with no fluid x_ff: half-way bounce-back f_i(x) = f*_j(x) + 6 w_j rho_w (c_i.u_w)
/// (6 = 2/c_s^2). At q = 1/2 both branches are half-way bounce-back with the moving-wall term.
/// The interpolation coefficients sum to one, so the formulas hold for the shifted populations.
/// rho_w is the density of x (the moving-wall term is then exact for the local density).
/// No coefficient depends on tau: unlike Mei-Luo-Shyy (singular at tau = 2), the scheme is safe
/// for a tau that varies from 0.5 to 1e4 between neighbouring cells.
///
/// Mass: interpolated and moving-wall bounce-back do not return to a cell the mass it sent into
/// the wall. Along a staircase the moving-wall term alone moves O(6 w u_w) per link through the
/// wall, in and out at neighbouring cells, so the imbalance of a single cell is large while the
/// net over the wall is small. The sweep returns that net (summed in a fixed order, so the result
/// does not depend on the thread count); the solver takes it back uniformly from the rest
/// populations of all fluid cells in the next collision, which conserves the total mass to
/// round-off without disturbing the flow. Removing each cell's own imbalance from its rest
/// population (Bao, Yuan & Schaefer, JCP 227 (2008) 8472) was tried and rejected: it makes
/// source-sink dipoles at the wall and a 6 % error in circular Couette flow (docs/numerics.md).
#pragma once

#include <cstddef>
#include <vector>

#include "lbm/boundary/link_list.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

/// The population that returns to fluid cell x along one link (the formulas above).
template <Real T>
inline T returned_population(const PdfField<T>& f, index_t x, const WallLink& link, T rho_w, double speed) {
  using L = D3Q19;
  const int j = link.dir, i = L::opposite(j);
  const T q = T(link.q);
  const T moving = T(6.0 * L::w[j] * link.cu_wall * speed) * rho_w;
  const T out_j = f(x, j);
  if (q >= T(0.5)) {
    const T inv2q = T(0.5) / q;
    return inv2q * out_j + (T(1) - inv2q) * f(x, i) + inv2q * moving;
  }
  if (link.second_fluid >= 0) return T(2) * q * out_j + (T(1) - T(2) * q) * f(link.second_fluid, j) + moving;
  return out_j + moving;
}

/// Density of cell x from its (shifted) populations.
template <Real T>
inline T cell_density(const PdfField<T>& f, index_t x) {
  T drho = 0;
  for (int i = 0; i < D3Q19::Q; ++i) drho += f(x, i);
  return T(1) + drho;
}

/// Fills the returning populations of every link. `speed` scales the wall velocities (a spin-up
/// ramp, 0..1); `imbalance` (one entry per boundary cell, resized here) receives the mass each cell
/// gets back minus what it sent. Returns the net mass the walls add in this step.
template <Real T>
double apply_walls(const LinkList& list, PdfField<T>& f, double speed, std::vector<double>& imbalance) {
  using L = D3Q19;
  const auto ncells = static_cast<std::ptrdiff_t>(list.cells.size());
  imbalance.resize(list.cells.size());
#pragma omp parallel for schedule(static) if (ncells > 256)
  for (std::ptrdiff_t k = 0; k < ncells; ++k) {
    const index_t x = list.cells[std::size_t(k)];
    const T rho_w = cell_density(f, x);
    double net = 0;
    for (index_t l = list.offsets[std::size_t(k)]; l < list.offsets[std::size_t(k) + 1]; ++l) {
      const WallLink& link = list.links[std::size_t(l)];
      const T in_i = returned_population(f, x, link, rho_w, speed);
      f(link.wall_cell, L::opposite(link.dir)) = in_i;
      net += double(in_i) - double(f(x, link.dir));
    }
    imbalance[std::size_t(k)] = net;
  }
  double total = 0;
  for (double v : imbalance) total += v;  // serial: independent of the thread count
  return total;
}

}  // namespace lbm
