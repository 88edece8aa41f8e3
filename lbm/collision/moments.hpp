/// \brief Density and velocity of a cell from its stored (post-collision) populations, and the
/// state that stores a given density and velocity. One definition for every module.
///
/// The collision adds the force F = w rho a to the momentum (w: the fill weight of an interface
/// cell, 1 elsewhere), so the stored momentum is rho u + F/2: u = (sum c g - F/2) / rho, which is the
/// velocity the last collision used (Guo's half-force shift). Shifted storage: rho = 1 + sum g.
#pragma once

#include "lbm/collision/body_force.hpp"
#include "lbm/collision/equilibrium.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

/// Density of cell x from its (shifted) populations.
template <class Pdf, Real T = typename Pdf::value_type>
inline T cell_density(const Pdf& f, index_t x) {
  T drho = 0;
  for (int i = 0; i < D3Q19::Q; ++i) drho += f(x, i);
  return T(1) + drho;
}

/// The same, summed in double whatever the storage precision (mass bookkeeping).
template <class Pdf, Real T = typename Pdf::value_type>
inline double cell_density_double(const Pdf& f, index_t x) {
  double drho = 0;
  for (int i = 0; i < D3Q19::Q; ++i) drho += double(f(x, i));
  return 1.0 + drho;
}

struct Macro {
  double rho, ux, uy, uz;
};

/// The macro of a cell at box coordinates (x, y) (they matter in a rotating frame only) whose
/// stored populations are `g`.
template <Real T>
inline Macro macro_of(const T (&g)[D3Q19::Q], double force_weight, const BodyForce& body, int x, int y) {
  using L = D3Q19;
  double drho = 0, j[3] = {0, 0, 0};
  for (int i = 0; i < L::Q; ++i) {
    const double v = g[i];
    drho += v;
    for (int d = 0; d < 3; ++d) j[d] += L::c[i][d] * v;
  }
  const double rho = 1.0 + drho, h = 0.5 * force_weight;
  if (!body.rotating())
    return {rho, j[0] / rho - h * body.a[0], j[1] / rho - h * body.a[1], j[2] / rho - h * body.a[2]};
  double u[3];
  body.velocity_from_stored(rho, j, force_weight, x, y, u);
  return {rho, u[0], u[1], u[2]};
}

template <class Pdf, Real T = typename Pdf::value_type>
Macro stored_macro(const Pdf& f, index_t n, double force_weight, const BodyForce& body) {
  T g[D3Q19::Q];
  for (int i = 0; i < D3Q19::Q; ++i) g[i] = f(n, i);
  if (!body.rotating()) return macro_of(g, force_weight, body, 0, 0);
  const auto [x, y, z] = f.grid().coords(n);
  return macro_of(g, force_weight, body, x, y);
}

/// Stores the equilibrium whose stored_macro is m (the momentum carries the half force).
template <class Pdf, Real T = typename Pdf::value_type>
void set_stored_equilibrium(Pdf& f, index_t n, const Macro& m, double force_weight, const BodyForce& body) {
  double s[3];
  const double u[3] = {m.ux, m.uy, m.uz};
  const auto [x, y, z] = f.grid().coords(n);
  body.stored_from_velocity(u, force_weight, x, y, s);
  const double usq = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  for (int i = 0; i < D3Q19::Q; ++i)
    f(n, i) = T(equilibrium_shifted<double>(i, m.rho - 1.0, m.rho, s[0], s[1], s[2], usq));
}

}  // namespace lbm
