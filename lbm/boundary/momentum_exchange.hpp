/// \brief Force and torque on the walls by momentum exchange over the link list (Ladd 1994;
/// Wen et al., JCP 266 (2014) 161 for moving walls).
///
/// Per link (fluid x, direction j into the wall, returning i = opposite(j)) the wall receives
///   dP = (f*_j(x) + f_i(x)) c_j        per time step,
/// where f*_j is the post-collision population sent into the wall and f_i the one the wall sweep
/// returns. In the shifted storage f = g + w, so 2 w_j c_j is added per link. Evaluated on the
/// post-collision state of a step, before the next wall sweep, so it sees exactly the populations
/// that the next step exchanges.
#pragma once

#include <functional>

#include "lbm/boundary/link_list.hpp"
#include "lbm/boundary/wall_sweep.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/pdf_field.hpp"

namespace lbm {

struct WallLoad {
  Vec3 force = Vec3::Zero();   ///< on the walls, lattice units (momentum per step)
  Vec3 torque = Vec3::Zero();  ///< about `centre`, lattice units
};

/// `select(link)` restricts the sum to some links (e.g. one of several walls); null: all links.
/// `flags` (a free surface; may be null) skips the links of cells that are not liquid, and the
/// load is then taken relative to the atmosphere's reference pressure rho_0 c_s^2 (the shifted
/// populations without the 2 w_j): a liquid that wets only part of a wall would otherwise push it
/// with the full reference pressure on the wetted part and nothing on the dry part. `contact` and
/// `fill`: the wall contact law the wall sweep applies (boundary/wall_sweep.hpp cell_returns).
template <class Pdf, Real T = typename Pdf::value_type>
WallLoad wall_load(const LinkList& list, const Pdf& f, double speed, const BodyForce& body, const Vec3& centre,
                   const std::function<bool(index_t cell, const WallLink&)>& select = nullptr,
                   const FlagField* flags = nullptr, const WallContact* contact = nullptr, const T* fill = nullptr) {
  using L = D3Q19;
  const Grid& g = f.grid();
  WallLoad load;
  const T a[3] = {T(body.a[0]), T(body.a[1]), T(body.a[2])};
  const HydrostaticFactors<T> hydro(a);
  for (std::size_t k = 0; k < list.cells.size(); ++k) {
    const index_t x = list.cells[k];
    if (flags && !flags->is_liquid(x)) continue;
    T ret[kMaxCellLinks], out[kMaxCellLinks];
    index_t nb[L::Q];
    const T rho_x = boundary_cell(f, x, nb);
    const int count = cell_returns(list, k, f, nb, rho_x, body, a, hydro, speed, flags, contact, fill, ret, out);
    const auto [cx, cy, cz] = g.coords(x);
    for (int l = 0; l < count; ++l) {
      const WallLink& link = list.links[std::size_t(list.offsets[k] + l)];
      if (select && !select(x, link)) continue;
      const int j = link.dir;
      const double m = double(out[l]) + double(ret[l]) + (flags ? 0.0 : 2.0 * L::w[j]);
      const Vec3 dp = m * Vec3(L::c[j][0], L::c[j][1], L::c[j][2]);
      const Vec3 at = Vec3(cx, cy, cz) + link.q * Vec3(L::c[j][0], L::c[j][1], L::c[j][2]) - centre;
      load.force += dp;
      load.torque += at.cross(dp);
    }
  }
  return load;
}

}  // namespace lbm
