/// \brief Density and velocity of a cell from its stored (post-collision) populations, and the
/// state that stores a given density and velocity. One definition for every module.
///
/// The collision adds the force F = w rho a to the momentum (w: the fill weight of an interface
/// cell, 1 elsewhere), so the stored momentum is rho u + F/2: u = (sum c g - F/2) / rho, which is the
/// velocity the last collision used (Guo's half-force shift). Shifted storage: rho = 1 + sum g.
#pragma once

#include "lbm/collision/equilibrium.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

struct Macro {
  double rho, ux, uy, uz;
};

template <class Pdf, Real T = typename Pdf::value_type>
Macro stored_macro(const Pdf& f, index_t n, double force_weight, const double accel[3]) {
  using L = D3Q19;
  double drho = 0, j[3] = {0, 0, 0};
  for (int i = 0; i < L::Q; ++i) {
    const double v = f(n, i);
    drho += v;
    for (int d = 0; d < 3; ++d) j[d] += L::c[i][d] * v;
  }
  const double rho = 1.0 + drho, h = 0.5 * force_weight;
  return {rho, j[0] / rho - h * accel[0], j[1] / rho - h * accel[1], j[2] / rho - h * accel[2]};
}

/// Stores the equilibrium whose stored_macro is m (the momentum carries the half force).
template <class Pdf, Real T = typename Pdf::value_type>
void set_stored_equilibrium(Pdf& f, index_t n, const Macro& m, double force_weight, const double accel[3]) {
  const double h = 0.5 * force_weight;
  const double ux = m.ux + h * accel[0], uy = m.uy + h * accel[1], uz = m.uz + h * accel[2];
  const double usq = ux * ux + uy * uy + uz * uz;
  for (int i = 0; i < D3Q19::Q; ++i) f(n, i) = T(equilibrium_shifted<double>(i, m.rho - 1.0, m.rho, ux, uy, uz, usq));
}

}  // namespace lbm
