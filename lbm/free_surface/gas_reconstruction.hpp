/// \brief Populations that stream into interface cells from the gas (Koerner et al. 2005, eq. 11):
///   f_i(x) = f_i^eq(rho_G, u) + f_opp^eq(rho_G, u) - f*_opp(x),   rho_G = rho_0 = 1,
/// with u the velocity of the interface cell x. This imposes the atmospheric pressure at the
/// surface, so the granular pressure P = c_s^2 (rho - rho_0) vanishes there. Only the directions
/// that come from gas are reconstructed (as FluidX3D does); they are written into the gas cell's
/// slot that x pulls, which belongs to this link alone. No surface tension: grains have none (a
/// curvature term -6 sigma kappa on rho_G would go here).
///
/// The same pass sets the overburden pressure of each interface cell, rho g_n phi / 2: its grains
/// lie on average phi/2 below the surface, with g_n the component of gravity into the liquid,
/// along n = grad(phi)/|grad(phi)| (zero on an overhang, where gravity pulls the cell off) (D3Q19-weighted differences
/// of the fill). The lattice pressure of an interface cell is ~0 (the gas imposes rho_0), so without this floor its
/// frictional strength mu P vanishes and on a steep incline (26 deg with the team parameters) the surface cell slides
/// off: the stress on it, about the mean of its own and its lower neighbour's, can then carry only
/// half its weight. With the floor the capacity is the continuum one, tan(theta) < mu_m.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lbm/collision/equilibrium.hpp"
#include "lbm/collision/moments.hpp"
#include "lbm/field/cell_loops.hpp"
#include "lbm/field/flag_field.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/free_surface/cell_types.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

namespace detail {
/// One interface cell's arithmetic: from its stored populations `g`, fill, box coordinates and the
/// fills `phi` of its neighbours (its own for a wall), its overburden and, for each direction i
/// whose bit is set in `from_gas` (its source x - c_i is gas), the population that streams in (`in`). Out of line, so
/// that every layout of the populations runs this same code (GCC fuses multiply-adds per inlined copy).
template <Real T>
[[gnu::noinline]] T gas_reconstruction_cell(const T (&g)[D3Q19::Q], double fill, const double (&phi)[D3Q19::Q],
                                            std::uint32_t from_gas, const BodyForce& body, int x, int y,
                                            T (&in)[D3Q19::Q]) {
  using L = D3Q19;
  const Macro m = macro_of(g, fill, body, x, y);
  double accel[3];
  body.position_part(x, y, accel);
  const T rho = T(m.rho), ux = T(m.ux), uy = T(m.uy), uz = T(m.uz);
  const T usq = ux * ux + uy * uy + uz * uz;
  double grad[3] = {0, 0, 0};
  for (int i = 1; i < L::Q; ++i)
    for (int d = 0; d < 3; ++d) grad[d] += 3.0 * L::w[i] * L::c[i][d] * phi[i];
  const double gn = std::sqrt(grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
  // Only where gravity presses the cell onto the liquid below it (a . grad(phi) > 0): an
  // overhang (a film under a wall, the lip of a cataracting bed) carries no overburden.
  const double a_n = gn > 0 ? std::max(0.0, accel[0] * grad[0] + accel[1] * grad[1] + accel[2] * grad[2]) / gn : 0.0;
  for (int i = 1; i < L::Q; ++i) {
    if (!(from_gas >> i & 1u)) continue;
    const int o = L::opposite(i);
    in[i] = equilibrium_shifted<T>(i, T(0), T(1), ux, uy, uz, usq) +
            equilibrium_shifted<T>(o, T(0), T(1), ux, uy, uz, usq) - g[o];
  }
  return T(0.5 * double(rho) * a_n * fill);
}
}  // namespace detail

/// `body` is the body force (collision/body_force.hpp); the interface cell's force is fill-weighted
/// as in the kernel, and its overburden takes the cell's own acceleration without the Coriolis term.
template <class Pdf, Real T = typename Pdf::value_type>
void reconstruct_from_gas(Pdf& f, const FlagField& flags, FreeSurfaceFields<T>& fs, const BodyForce& body) {
  using L = D3Q19;
  const Grid& g = f.grid();
  for_each_listed(
      fs.interface_cells,
      [&](index_t n) {  // list_interface_cells: this step's
        const auto [x, y, z] = g.coords(n);
        index_t nb[L::Q];  // x + c_i, once for both loops (the source of direction i is nb[opposite(i)])
        neighbour_indices(g, x, y, z, nb);
        const double fill = double(fs.fill[std::size_t(n)]);
        T pops[L::Q], in[L::Q];
        double phi[L::Q];
        std::uint32_t from_gas = 0;
        for (int i = 0; i < L::Q; ++i) {
          pops[i] = f.sent(n, i, nb[i]);
          phi[i] = (flags[nb[i]] & kWall) ? fill : double(fs.fill[std::size_t(nb[i])]);
          if (i > 0 && (flags[nb[L::opposite(i)]] & kGas)) from_gas |= 1u << i;
        }
        fs.overburden[std::size_t(n)] = detail::gas_reconstruction_cell<T>(pops, fill, phi, from_gas, body, x, y, in);
        for (int i = 1; i < L::Q; ++i)
          if (from_gas >> i & 1u) f.sent(nb[L::opposite(i)], i, n) = in[i];  // the source x - c_i: its + c_i is n
      },
      128);  // hundreds of cycles per cell: worth two threads from a few hundred cells
}

}  // namespace lbm
