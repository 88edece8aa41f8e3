/// \brief The collision of one cell, shared by every stream-collide kernel: moments, the
/// force-corrected deviatoric stress, tau from the rheology (clipped), TRT/BGK with Guo forcing.
/// The kernels differ only in where they read the 19 pre-collision populations and where they
/// write the 19 post-collision ones (collision/stream_collide.hpp: the readable pull reference;
/// collision/stream_collide_fast.hpp: in-place AA and vectorised pull); this is the physics, once.
///
/// With f the pulled populations (shifted, the wall's net mass already taken from f_0):
///  1. drho = sum f, rho = 1 + drho, u = (sum c f + F/2)/rho with F = w rho a (w: an interface
///     cell's fill, else 1);
///  2. Pi* = sum c c f - drho c_s^2 I - rho u u - c (F u + u F) (KernelParams::guo_second_moment), its deviatoric norm
///     Q, P = max(c_s^2 drho, floor);
///  3. omega+ = 1/tau+ from the rheology, clipped to [1/tau_max, 1/tau_min] (clips reported),
///     capped at 1/tau_min_interface in interface cells;
///  4. TRT: g*_i = f_i - w+ (f_i^+ - g_i^eq+) - w- (f_i^- - g_i^eq-) + (1 - w+/2) F_i^+ + (1 - w-/2) F_i^-
///     for the moving pairs; the rest population closes the mass balance exactly (below).
///     Optionally (KernelParams::tau_bulk > 0) the bulk mode, the trace of Pi*, relaxes with
///     min(tau+, tau_b) (Dellar, PRE 64 (2001) 031203): bulk viscosity zeta = (2/3) rho c_s^2
///     (min(tau+, tau_b) - 1/2) instead of (2/3) rho nu. In the quasi-static bed (tau+ ~ 1e3) a
///     compression then relaxes in about tau_b steps instead of tau+ (docs/stability.md); where
///     tau+ < tau_b (the flowing layer, a liquid) nothing changes: a larger bulk viscosity there
///     made a water dam break less stable. The deviatoric stress, hence the shear rate that the
///     rheology reads, is unchanged. Guo's even source keeps the factor 1 - w+/2 on
///     the trace too (an O(F.u) error in the bulk mode only).
/// Everything is inline and branch-free enough for the compiler to vectorise a loop over cells.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "lbm/collision/equilibrium.hpp"
#include "lbm/collision/forcing.hpp"
#include "lbm/core/types.hpp"
#include "lbm/lattice/d3q19.hpp"
#include "lbm/rheology/bounds.hpp"
#include "lbm/rheology/relaxation.hpp"

namespace lbm {

/// The per-sweep constants of the collision, in the storage precision.
template <Real T>
struct CollisionConstants {
  T ax, ay, az;            ///< body acceleration
  T omega_min, omega_max;  ///< 1/tau_max, 1/tau_min (RelaxationBounds)
  T p_min;                 ///< RelaxationBounds::p_min
  T rest_shift;            ///< taken from a fluid cell's rest population (the walls' net mass)
  T omega_max_interface;   ///< 1 / the floor of tau in interface cells
  T even_source;           ///< 1: Guo's second-moment source kept; 0: first-moment forcing
  T stress_correction;     ///< c of the accelerating correction (-1/2) or 0 (first moment)
  T omega_bulk;            ///< 1/tau_bulk: the bulk mode relaxes apart; 0: plain TRT
  /// A rotating frame (collision/body_force.hpp; used by the kernels instantiated with Rot):
  /// its rate, rate squared and change per step, and r of cell (0, 0) of the box.
  T omega, omega2, domega, ox, oy;
};

/// What one cell's collision leaves besides its populations.
template <Real T>
struct CellCollision {
  T tau;     ///< tau+ used
  T Q;       ///< sqrt(2 Pi*_dev : Pi*_dev)
  T rho;     ///< density
  T P_raw;   ///< c_s^2 drho before the floor
  T wp;      ///< omega+
  T dev[6];  ///< Pi*_dev: xx yy zz xy xz yz
  /// Bits 0-1: 0 none, 1 raised to tau_min, 2 lowered to tau_max, 3 unyielded (also at tau_max);
  /// bit 2 (4): not clipped, and the inertial number outside the law's well-posed range.
  LaneInt<T> clip;
};

/// Collides one cell: `f` holds its pulled populations (f_0 already corrected by rest_shift);
/// `g` receives the post-collision ones. `interface`, `weight` (fill of an interface cell, else 1),
/// `p_floor` (pressure floor), `c_mem` (the stress correction's coefficient, the
/// sweep's constant) and `tau_prev` (the previous tau, for lagged solves) are the cell's own inputs.
/// With Rot (a rotating frame), `rx`, `ry` are the cell's box coordinates x, y: the body force
/// adds the centrifugal, Euler and Coriolis terms (collision/body_force.hpp), the last solved
/// together with the velocity.
template <Real T, bool Rot = false, class Collision, class Rheology>
LBM_INLINE CellCollision<T> collide_cell(const T (&f)[D3Q19::Q], T (&g)[D3Q19::Q], index_t n, bool interface, T weight,
                                         T p_floor, T c_mem, T tau_prev, const CollisionConstants<T>& k,
                                         const Collision& collision, const Rheology& rheology, T rx = T(0),
                                         T ry = T(0)) {
  using L = D3Q19;
  const T cs2 = T(L::cs2);
  T drho = f[0], jx = 0, jy = 0, jz = 0;
  T pxx = 0, pyy = 0, pzz = 0, pxy = 0, pxz = 0, pyz = 0;
  // On the sum and difference of each pair (i, opposite i = i + 1): the second moment is even in
  // c_i, the momentum odd, so each pair adds once (a third fewer additions than population by
  // population). Only the nonzero velocity components enter (add_scaled: no instruction for a
  // zero one).
  unroll<1, L::Q, 2>([&](auto ic) LBM_INLINE_LAMBDA {
    constexpr int i = ic, ib = i + 1;
    constexpr int cx = L::c[i][0], cy = L::c[i][1], cz = L::c[i][2];
    const T sum = f[i] + f[ib], diff = f[i] - f[ib];
    drho += sum;
    add_scaled<cx>(jx, diff), add_scaled<cy>(jy, diff), add_scaled<cz>(jz, diff);
    add_scaled<cx * cx>(pxx, sum), add_scaled<cy * cy>(pyy, sum), add_scaled<cz * cz>(pzz, sum);
    add_scaled<cx * cy>(pxy, sum), add_scaled<cx * cz>(pxz, sum), add_scaled<cy * cz>(pyz, sum);
  });
  const T rho = T(1) + drho;
  const T inv_rho = T(1) / rho;
  T fx, fy, fz, ux, uy, uz;
  if constexpr (Rot) {
    const T px = rx + k.ox, py = ry + k.oy;
    const T ax = k.ax + k.omega2 * px + k.domega * py, ay = k.ay + k.omega2 * py - k.domega * px;
    const T vx = jx * inv_rho + T(0.5) * weight * ax, vy = jy * inv_rho + T(0.5) * weight * ay;
    const T b = weight * k.omega, inv = T(1) / (T(1) + b * b);
    ux = (vx + b * vy) * inv, uy = (vy - b * vx) * inv;
    uz = jz * inv_rho + T(0.5) * weight * k.az;
    fx = weight * rho * (ax + T(2) * k.omega * uy), fy = weight * rho * (ay - T(2) * k.omega * ux);
    fz = weight * rho * k.az;
  } else {
    fx = weight * rho * k.ax, fy = weight * rho * k.ay, fz = weight * rho * k.az;
    ux = (jx + T(0.5) * fx) * inv_rho, uy = (jy + T(0.5) * fy) * inv_rho, uz = (jz + T(0.5) * fz) * inv_rho;
  }
  const T usq = ux * ux + uy * uy + uz * uz;

  // Force-corrected non-equilibrium second moment (the shift's w_i c c sums to c_s^2 I):
  // Pi^neq - c (F u + u F) with c = -1/2 (accelerating), the stored amount a_n (steady) or 0.
  const T c = c_mem;
  pxx += -drho * cs2 - rho * ux * ux - T(2) * c * fx * ux;
  pyy += -drho * cs2 - rho * uy * uy - T(2) * c * fy * uy;
  pzz += -drho * cs2 - rho * uz * uz - T(2) * c * fz * uz;
  pxy += -rho * ux * uy - c * (fx * uy + ux * fy);
  pxz += -rho * ux * uz - c * (fx * uz + ux * fz);
  pyz += -rho * uy * uz - c * (fy * uz + uy * fz);
  // The deviator's parts are returned too (the stress output), so Q is not deviator_norm() here.
  const T tr = (pxx + pyy + pzz) / T(3);
  const T dxx = pxx - tr, dyy = pyy - tr, dzz = pzz - tr;
  const T Q = std::sqrt(T(2) * (dxx * dxx + dyy * dyy + dzz * dzz + T(2) * (pxy * pxy + pxz * pxz + pyz * pyz)));
  const T P_raw = cs2 * drho;
  const CellStress<T> cell{Q, rho, std::max(P_raw, p_floor)};

  // The rheology gives omega+ = 1/tau+ (rheology/relaxation.hpp), clipped in omega: the same
  // bounds as tau_min, tau_max, without a division for the clip.
  LaneInt<T> clip = 0;
  T wp = clip_omega(relaxation_rate(rheology, n, cell, tau_prev), k.omega_min, k.omega_max, clip);
  // A cell governed by the law (not clipped) whose inertial number lies outside the law's
  // well-posed range (rheology/well_posedness.hpp) is counted: bit 2 of the clip code. Both tests
  // are evaluated (&, not &&): a short-circuit keeps GCC from vectorising the cell loop, which then
  // runs 4x slower (lbm_bench --model trt_mu_i).
  if constexpr (requires { rheology.ill_posed(cell, wp); })
    clip |= LaneInt<T>((clip == 0) & rheology.ill_posed(cell, wp)) << 2;
  if (interface) wp = std::min(wp, k.omega_max_interface);
  const T tau = T(1) / wp;
  const T wm = collision.omega_minus(wp);
  const T kp = T(1) - T(0.5) * wp, km = T(1) - T(0.5) * wm;

  // Moving populations in pairs; the rest population then closes the mass balance exactly:
  // in float the rounding of the equilibrium's second-order terms does not cancel, and without
  // the closure leaves a systematic mass drift (1e-6 per 2e4 steps in a sloshing tank).
  //  - double: g_0 = drho - sum of the stored moving g_i, summed in double (drho is the incoming
  //    mass, the same pair sums bit for bit);
  //  - float: g_0 = f_0 + sum_i (f_i - g_i), each difference taken from the stored values, so
  //    that it holds the rounding of g_i; the differences are the small collision changes, so
  //    their own rounding in float is far below that of one population, and no population is
  //    converted to double (the drift stays three orders below its bound 1e-6:
  //    tests/verification/free_surface_test.cpp).
  constexpr bool wide = std::is_same_v<T, double>;
  [[maybe_unused]] double moved = 0;
  [[maybe_unused]] T change = 0;
  // Per pair (i, opposite i = i + 1): the even and odd parts of the equilibrium and of Guo's term
  // (c_i.u and c_i.F are odd in c_i), from their shared parts.
  const T eq_base = drho - T(1.5) * rho * usq;
  const T guo_base = T(-3) * (ux * fx + uy * fy + uz * fz);
  const T src_p = k.even_source * kp;
  // The bulk (trace) mode of the non-equilibrium relaxes with max(omega_b, omega+) instead of
  // omega+ (when on): its Hermite projection is (3/2) w_i tr(Pi*) (|c_i|^2 - 1), tr/24 on the diagonal links,
  // 0 on the axis links, and the rest population takes the balance through the mass closure.
  // (Off, omega_b = 0, the factor max(-omega+, 0) is 0: plain TRT bit for bit.)
  const T bulk = std::max(k.omega_bulk - wp, T(0)) * (pxx + pyy + pzz) * T(1.0 / 24.0);
  unroll<1, L::Q, 2>([&](auto ic) LBM_INLINE_LAMBDA {
    constexpr int i = ic, ib = i + 1;
    const T cu = dot_c<i>(ux, uy, uz), cf = dot_c<i>(fx, fy, fz);
    const T fp = T(0.5) * (f[i] + f[ib]), fm = T(0.5) * (f[i] - f[ib]);  // the moments' pair sums
    const EvenOdd<T> e = equilibrium_pair<i>(eq_base, rho, cu);
    const GuoTerms<T> F = guo_pair<i>(guo_base, cu, cf);
    constexpr bool diagonal = L::c[i][0] * L::c[i][0] + L::c[i][1] * L::c[i][1] + L::c[i][2] * L::c[i][2] == 2;
    T dp = -wp * (fp - e.even) + src_p * F.even;
    if constexpr (diagonal) dp -= bulk;
    const T dm = -wm * (fm - e.odd) + km * F.odd;
    const T out_i = f[i] + dp + dm, out_b = f[ib] + dp - dm;
    g[i] = out_i;
    g[ib] = out_b;
    if constexpr (wide)
      moved += out_i + out_b;
    else
      change += (f[i] - out_i) + (f[ib] - out_b);
  });
  // = f0 - w+ (f0 - f0^eq) + (1 - w+/2) F0^+ up to round-off
  if constexpr (wide)
    g[0] = drho - moved;
  else
    g[0] = f[0] + change;
  return {tau, Q, rho, P_raw, wp, {dxx, dyy, dzz, pxy, pxz, pyz}, clip};
}

/// The sweep constants from the kernel parameters.
template <Real T, class Params>
inline CollisionConstants<T> collision_constants(const Params& p, bool second_moment) {
  return {T(p.ax),
          T(p.ay),
          T(p.az),
          T(1 / p.bounds.tau_max),
          T(1 / p.bounds.tau_min),
          T(p.bounds.p_min),
          T(p.rest_shift),
          T(1 / p.interface_tau_min),
          second_moment ? T(1) : T(0),
          second_moment ? T(-0.5) : T(0),
          p.tau_bulk > 0 ? T(1 / p.tau_bulk) : T(0),
          T(p.body.omega),
          T(p.body.omega * p.body.omega),
          T(p.body.domega),
          T(p.body.ox),
          T(p.body.oy)};
}

}  // namespace lbm
