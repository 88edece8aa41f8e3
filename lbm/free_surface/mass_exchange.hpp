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

#include "lbm/field/flag_field.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/free_surface/cell_types.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

template <Real T>
void exchange_mass(const PdfField<T>& f, const FlagField& flags, FreeSurfaceFields<T>& fs) {
  using L = D3Q19;
  const Grid& g = f.grid();
#pragma omp parallel for collapse(2) schedule(static) if (g.size() > 4096)
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        const index_t n = g.index(x, y, z);
        if (!(flags[n] & kInterface)) continue;
        double dm = 0;
        const double phi = fs.fill[std::size_t(n)];
        for (int i = 1; i < L::Q; ++i) {
          const index_t nb = g.neighbour(x, y, z, L::c[i][0], L::c[i][1], L::c[i][2]);
          const std::uint8_t fl = flags[nb];
          if (!(fl & kLiquid)) continue;
          const double flux = double(f(nb, L::opposite(i))) - double(f(n, i));
          dm += (fl & kFluid) ? flux : 0.5 * (phi + double(fs.fill[std::size_t(nb)])) * flux;
        }
        fs.mass[std::size_t(n)] += dm;
      }
}

}  // namespace lbm
