/// \brief Mass exchange across the links of interface cells (Koerner et al. 2005, eq. 9-10).
///
/// Through the link from interface cell x to its neighbour y = x + c_i go f*_i(x) (out) and
/// f*_opp(y) (in), both post-collision populations of the previous step:
///   dm_i = f*_opp(y) - f*_i(x)                               y fluid
///   dm_i = (phi(x) + phi(y))/2 (f*_opp(y) - f*_i(x))         y interface
///   dm_i = 0                                                 y gas or wall
/// The exchange is antisymmetric in x and y, and a fluid cell's density changes by exactly the
/// opposite amount when it streams, so the total mass is unchanged. The shift w_i cancels in the
/// differences. Summed in double.
#pragma once

#include <cstddef>

#include "lbm/field/cell_loops.hpp"
#include "lbm/field/flag_field.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/free_surface/cell_types.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

/// `f`: the post-collision populations (PdfField, or InPlacePdf in either layout).
template <class Pdf, Real T = typename Pdf::value_type>
void exchange_mass(const Pdf& f, const FlagField& flags, FreeSurfaceFields<T>& fs) {
  using L = D3Q19;
  const Grid& g = f.grid();
  for_each_listed(
      fs.interface_cells,
      [&](index_t n) {  // list_interface_cells: this step's
        const auto [x, y, z] = g.coords(n);
        double dm = 0;
        const double phi = fs.fill[std::size_t(n)];
        for_each_neighbour(g, x, y, z, [&](int i, index_t nb) {
          const std::uint8_t fl = flags[nb];
          if (!(fl & kLiquid)) return;
          // What nb sends to n against what n sends to nb (nb - c_i = n).
          const double flux = double(f.sent(nb, L::opposite(i), n)) - double(f.sent(n, i, nb));
          dm += (fl & kFluid) ? flux : 0.5 * (phi + double(fs.fill[std::size_t(nb)])) * flux;
        });
        fs.mass[std::size_t(n)] += dm;
      },
      128);
}

}  // namespace lbm
