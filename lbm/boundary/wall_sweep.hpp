/// \brief The wall sweep: fills, for every boundary link, the population that returns from the
/// wall, from the post-collision populations of the previous step. Runs before stream-collide.
///
/// For a link from fluid cell x (direction j into the wall, returning direction i = opposite(j),
/// second fluid node x_ff = x - c_j), with post-collision populations f* (Bouzidi, Firdaouss &
/// Lallemand, PoF 13 (2001) 3452; Krueger et al. 2017, eq. 11.3x):
///   q <  1/2:  f_i(x) = 2q f*_j(x) + (1 - 2q) f*_j(x_ff)              + 6 w_j rho_w (c_i.u_w)
///   q >= 1/2:  f_i(x) = f*_j(x)/(2q) + (2q - 1)/(2q) f*_i(x)          + 6 w_j rho_w (c_i.u_w) / (2q)
///   q <  1/2 with no fluid x_ff: half-way bounce-back f_i(x) = f*_j(x) + 6 w_j rho_w (c_i.u_w)
/// (6 = 2/c_s^2), applied to the deviation of each population from its cell's rest state (see
/// returned_population). At q = 1/2 both branches are half-way bounce-back with the moving-wall term.
/// The interpolation coefficients sum to one, so the formulas hold for the shifted populations.
/// rho_w is the reference density of x (LinkList::rho_ref, its initial density), not its current
/// one: with the current density a cell denser than the rest gets more mass from the moving-wall
/// term wherever its links' sum of c.u_w is positive, and that feedback grows at high tau (a full
/// drum in solid-body rotation at tau 1143.5 blew up for u_w >= 0.003 with either scheme; with the
/// reference density it keeps omega x r to 8.5e-5 at u_w = 0.01: test_solid_body). FluidX3D takes
/// rho_w = 1 for mass conservation; the initial (hydrostatic) density keeps the wall speed right
/// at the bottom of a deep bed to the density change since the start.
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

#include <cmath>
#include <cstddef>
#include <vector>

#include "lbm/boundary/link_list.hpp"
#include "lbm/boundary/wall_contact.hpp"
#include "lbm/collision/moments.hpp"
#include "lbm/core/exact_sum.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/cell_loops.hpp"
#include "lbm/field/flag_field.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

/// Post-collision population j of a cell of density rho at rest under the body acceleration a
/// (shifted): g_j = w_j (rho - 1) + 1.5 w_j rho c_j.a (the rest state carries momentum F/2 after
/// the collision; Guo's even part vanishes at u = 0).
template <Real T>
inline T rest_population(int j, T rho, const T a[3]) {
  using L = D3Q19;
  const T ca = T(L::c[j][0]) * a[0] + T(L::c[j][1]) * a[1] + T(L::c[j][2]) * a[2];
  return T(L::w[j]) * ((rho - T(1)) + T(1.5) * rho * ca);
}

/// Density of the hydrostatic rest state one link behind a cell of density rho (at x - c_j):
/// c_s^2 grad rho = rho a, so rho(x - c_j) = rho exp(-3 a.c_j).
template <Real T>
inline T hydrostatic_density(T rho, int j, const T a[3]) {
  using L = D3Q19;
  const T ca = T(L::c[j][0]) * a[0] + T(L::c[j][1]) * a[1] + T(L::c[j][2]) * a[2];
  return rho * std::exp(T(-3) * ca);
}

/// hydrostatic_density(1, j, a) = exp(-3 a.c_j) for every direction, once per sweep (the
/// acceleration is the same for every link; an exponential per link was a few per cent of the drum
/// step). rho h[j] is hydrostatic_density(rho, j, a) bit for bit.
template <Real T>
struct HydrostaticFactors {
  T h[D3Q19::Q];
  explicit HydrostaticFactors(const T a[3]) {
    for (int j = 0; j < D3Q19::Q; ++j) h[j] = hydrostatic_density(T(1), j, a);
  }
};

namespace detail {
/// returned_population's arithmetic on the three populations it reads (f*_j(x), f*_i(x) and
/// f*_j(x_ff); `second`: x_ff is liquid). Out of line, so that every layout of the populations
/// runs this same code (GCC fuses multiply-adds per inlined copy: -ffp-contract=fast).
template <Real T>
[[gnu::noinline]] T returned_value(T f_xj, T f_xi, T f_ffj, bool second, const WallLink& link, T rho_x, T rho_wall,
                                   const T a[3], const HydrostaticFactors<T>& hydro, double speed) {
  using L = D3Q19;
  const int j = link.dir, i = L::opposite(j);
  const T q = T(link.q);
  const T moving = T(6.0 * L::w[j] * link.cu_wall * speed) * rho_wall;
  if (q == T(0.5)) return f_xj + moving;  // half-way: the split cancels; keep it exact in float
  const T rest_j = rest_population<T>(j, rho_x, a);
  if (q > T(0.5)) {
    const T inv2q = T(0.5) / q;
    const T dev_j = f_xj - rest_j, dev_i = f_xi - rest_population<T>(i, rho_x, a);
    return rest_j + inv2q * dev_j + (T(1) - inv2q) * dev_i + inv2q * moving;
  }
  if (second) {
    const T dev_ff = f_ffj - rest_population<T>(j, rho_x * hydro.h[j], a);
    const T dev_j = f_xj - rest_j;
    return rest_j + T(2) * q * dev_j + (T(1) - T(2) * q) * dev_ff + moving;
  }
  return f_xj + moving;
}
}  // namespace detail

/// The population that returns to fluid cell x along one link. Each post-collision population is
/// split into the hydrostatic rest state of its own cell (rest_population) and the deviation from
/// it; the rest part is bounced back as it is and only the deviation is interpolated. Plain Bouzidi
/// interpolates the density difference between x and x_ff and the force's odd part too, which
/// drives spurious currents of order g_lat at a curved wall under gravity (7e-5 in a resting
/// R = 32 drum with g_lat = 1.6e-4, 3 % of a rolling drum's wall speed); split this way, a fluid at
/// rest stays at rest to round-off. The rest state of the second node x_ff is the hydrostatic one
/// seen from x (hydrostatic_density), never x_ff's own density: splitting off the actual rest
/// state of x_ff adds (1 - 2q) w_j (rho_x - rho_ff) to the returned population, so a cell denser
/// than its neighbour gets more mass back. That feedback grows wherever the odd modes are barely
/// damped (TRT at tau+ >~ 30, where omega- -> 2): circular Couette flow blew up at tau 30.5, and in
/// the drum the wall cells' noise fluidised a one-cell layer along the wall (mu(I) saw a large
/// strain rate), on which the whole bed slid at 0.65 omega (docs/numerics.md section 11). Without
/// a body force the split changes nothing (the coefficients sum to one).
/// `hydro` holds the sweep's HydrostaticFactors of `a`; `flags` (may be null: every cell liquid)
/// says whether the second node is gas at this step.
/// `nb` holds the cells x + c_i (field/cell_loops.hpp neighbour_indices).
template <class Pdf, Real T = typename Pdf::value_type>
inline T returned_population(const Pdf& f, index_t x, const index_t (&nb)[D3Q19::Q], const WallLink& link, T rho_x,
                             T rho_wall, const T a[3], const HydrostaticFactors<T>& hydro, double speed,
                             const FlagField* flags = nullptr) {
  const int j = link.dir, i = D3Q19::opposite(j);
  const bool second = link.second_fluid >= 0 && (!flags || flags->is_liquid(link.second_fluid));
  // x + c_j is the wall cell, x + c_i = x - c_j the second node, whose population j goes to x.
  const T f_ff = second && link.q < 0.5 ? f.sent(link.second_fluid, j, x) : T(0);
  return detail::returned_value(f.sent(x, j, nb[j]), link.q > 0.5 ? f.sent(x, i, nb[i]) : T(0), f_ff, second, link,
                                rho_x, rho_wall, a, hydro, speed);
}

/// The cells x + c_i of boundary cell x and its density (summed as cell_density does).
template <class Pdf, Real T = typename Pdf::value_type>
inline T boundary_cell(const Pdf& f, index_t x, index_t (&nb)[D3Q19::Q]) {
  const auto [cx, cy, cz] = f.grid().coords(x);
  neighbour_indices(f.grid(), cx, cy, cz, nb);
  T drho = 0;
  for (int i = 0; i < D3Q19::Q; ++i) drho += f.sent(x, i, nb[i]);
  return T(1) + drho;
}

/// The populations that cell list.cells[k] (density rho_x, neighbours nb: boundary_cell) gets back from its wall links,
/// in link order, into `ret` (and what it sent, f*_j, into `out`); returns the number of links. With `contact`
/// (enabled; a free surface, so `flags` and the interface fills `fill` are given) they go through the wall contact law
/// (boundary/wall_contact.hpp): Coulomb slip, and the air at the wall for interface cells in tension. The wall sweep
/// writes them; the momentum exchange reads them. `hydro` holds the HydrostaticFactors of the uniform acceleration `a`
/// (body.a); in a rotating frame the rest state is the one of the cell's own acceleration (body.position_part: gravity,
/// centrifugal and Euler terms; the Coriolis term vanishes at rest), factors computed per cell.
template <class Pdf, Real T = typename Pdf::value_type>
inline int cell_returns(const LinkList& list, std::size_t k, const Pdf& f, const index_t (&nb)[D3Q19::Q], T rho_x,
                        const BodyForce& body, const T a[3], const HydrostaticFactors<T>& hydro, double speed,
                        const FlagField* flags, const WallContact* contact, const T* fill, T (&ret)[kMaxCellLinks],
                        T (&out)[kMaxCellLinks]) {
  using L = D3Q19;
  const index_t x = list.cells[k], first = list.offsets[k];
  const int count = int(list.offsets[k + 1] - first);
  const T rho_w = T(list.reference_density(k));
  if (body.rotating()) {
    const auto [cx, cy, cz] = f.grid().coords(x);
    double ap[3];
    body.position_part(cx, cy, ap);
    const T al[3] = {T(ap[0]), T(ap[1]), T(ap[2])};
    const HydrostaticFactors<T> local(al);
    for (int l = 0; l < count; ++l) {
      const WallLink& link = list.links[std::size_t(first + l)];
      ret[l] = returned_population(f, x, nb, link, rho_x, rho_w, al, local, speed, flags);
      out[l] = f.sent(x, link.dir, nb[link.dir]);
    }
  } else {
    for (int l = 0; l < count; ++l) {
      const WallLink& link = list.links[std::size_t(first + l)];
      ret[l] = returned_population(f, x, nb, link, rho_x, rho_w, a, hydro, speed, flags);
      out[l] = f.sent(x, link.dir, nb[link.dir]);
    }
  }
  if (!contact || !contact->enabled()) return count;
  double m[kMaxCellLinks];
  for (int l = 0; l < count; ++l) {
    const WallLink& link = list.links[std::size_t(first + l)];
    m[l] = 6.0 * L::w[link.dir] * double(rho_w) * (link.q > 0.5 ? 0.5 / link.q : 1.0);
  }
  const bool interface = flags && flags->is_interface(x);
  const Macro u = stored_macro(f, x, interface && fill ? double(fill[x]) : 1.0, body);
  const double uv[3] = {u.ux, u.uy, u.uz};
  apply_contact(*contact, list, k, speed, out, m, ret, double(rho_x), interface, uv);
  return count;
}

/// Fills the returning populations of every link. `speed` scales the wall velocities (a spin-up
/// ramp, 0..1), `body` is the body force (lattice units; a plain acceleration array converts); `imbalance` (one entry
/// per boundary cell, resized here) receives the mass each cell gets back minus what it sent. With `flags` (a free
/// surface) gas cells are skipped and only fluid cells count in the imbalance: an interface cell's mass is tracked
/// apart from its populations. `contact` and `fill`: as for cell_returns. Returns the net mass the walls add to the
/// fluid cells in this step (of the counted cells, summed exactly; also in `exact`).
template <class Pdf, Real T = typename Pdf::value_type>
double apply_walls(const LinkList& list, Pdf& f, double speed, const BodyForce& body, std::vector<double>& imbalance,
                   const FlagField* flags = nullptr, ExactSum* exact = nullptr, const WallContact* contact = nullptr,
                   const T* fill = nullptr) {
  using L = D3Q19;
  const auto ncells = static_cast<std::ptrdiff_t>(list.cells.size());
  imbalance.resize(list.cells.size());
  const T a[3] = {T(body.a[0]), T(body.a[1]), T(body.a[2])};
  const HydrostaticFactors<T> hydro(a);
#pragma omp parallel for schedule(static) if (ncells > 256)
  for (std::ptrdiff_t k = 0; k < ncells; ++k) {
    const index_t x = list.cells[std::size_t(k)];
    imbalance[std::size_t(k)] = 0;
    if (flags && !flags->is_liquid(x)) continue;
    T ret[kMaxCellLinks], out[kMaxCellLinks];
    index_t nb[L::Q];
    const T rho_x = boundary_cell(f, x, nb);
    const int count =
        cell_returns(list, std::size_t(k), f, nb, rho_x, body, a, hydro, speed, flags, contact, fill, ret, out);
    double net = 0;
    const index_t first = list.offsets[std::size_t(k)];
    for (int l = 0; l < count; ++l) {
      const WallLink& link = list.links[std::size_t(first + l)];
      f.sent(link.wall_cell, L::opposite(link.dir), x) = ret[l];  // the wall cell is x + c_dir
      net += double(ret[l]) - double(out[l]);
    }
    imbalance[std::size_t(k)] = (!flags || flags->is_fluid(x)) ? net : 0.0;
  }
  // An exact sum (core/exact_sum.hpp): the same for any thread count and any split of the box
  // over ranks; only the cells a rank owns count (LinkList::counted).
  ExactSum total;
  for (std::size_t k = 0; k < imbalance.size(); ++k)
    if (list.counted.empty() || list.counted[k]) total.add(imbalance[k]);
  if (exact) *exact = total;
  return total.value();
}

}  // namespace lbm
