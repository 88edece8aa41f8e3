#include "lbm/units/discretisation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "lbm/core/error.hpp"

namespace lbm {

namespace {
constexpr double kCs = 0.57735026918962576;  // 1/sqrt(3)
constexpr double kTauFloor = 0.5 + 1e-4;     // below this TRT is not stable in practice
}  // namespace

Discretisation derive_discretisation(const DiscretisationRequest& r) {
  if (!(r.length > 0)) throw Error(fmt::format("discretisation: length = {} m must be > 0", r.length));
  if (r.cells < 4) throw Error(fmt::format("discretisation: cells = {} must be >= 4", r.cells));
  if (!(r.compressibility > 0 && r.compressibility <= 0.2))
    throw Error(fmt::format("discretisation: compressibility budget = {} must lie in (0, 0.2]; 0.02-0.05 is usual",
                            r.compressibility));
  if (!(r.mach_max > 0 && r.mach_max <= kMachLimit))
    throw Error(fmt::format("discretisation: mach_max = {} must lie in (0, {}]", r.mach_max, kMachLimit));

  Discretisation d;
  d.froude = r.froude;
  const double dx = r.length / r.cells;
  d.dt_compressibility =
      (r.gravity > 0 && r.height > 0) ? dx * std::sqrt(r.compressibility / (3.0 * r.gravity * r.height)) : INFINITY;
  d.dt_mach = r.u_max > 0 ? r.mach_max * kCs * dx / r.u_max : INFINITY;
  if (!std::isfinite(d.dt_compressibility) && !std::isfinite(d.dt_mach))
    throw Error("discretisation: neither gravity nor a velocity sets the time step; give u_max > 0 or gravity > 0");
  d.dt_reynolds = (r.cell_reynolds_max > 0 && r.nu_floor_lat > 0 && r.u_max > 0)
                      ? r.cell_reynolds_max * r.nu_floor_lat * dx / r.u_max
                      : INFINITY;
  const double dt = std::min({d.dt_compressibility, d.dt_mach, d.dt_reynolds});
  d.dt_limited_by = dt == d.dt_compressibility ? "compressibility budget"
                    : dt == d.dt_mach          ? "Mach limit"
                                               : "cell Reynolds number bound";
  d.units = {dx, dt, r.rho0};

  const UnitConverter& u = d.units;
  d.g_lat = u.acceleration_to_lattice(r.gravity);
  d.u_max_lat = u.velocity_to_lattice(r.u_max);
  d.mach = d.u_max_lat / kCs;
  d.hydrostatic_compression = 3.0 * d.g_lat * u.length_to_lattice(r.height);
  d.nu_min_lat = u.viscosity_to_lattice(r.nu_min);
  d.nu_max_lat = u.viscosity_to_lattice(r.nu_max);
  d.tau_min = tau_from_nu(d.nu_min_lat);
  d.tau_max = tau_from_nu(d.nu_max_lat);

  if (d.mach > kMachLimit + 1e-12)
    throw Error(
        fmt::format("discretisation: Mach number {:.3f} exceeds {}; lower mach_max or u_max", d.mach, kMachLimit));
  if (r.nu_min > 0 && d.tau_min < kTauFloor) {
    const double nu_needed = nu_from_tau(kTauFloor) * dx * dx / dt;
    throw Error(fmt::format(
        "discretisation: tau_min = {:.6f} (nu_min = {:.3g} m2/s at dx = {:.3g} m, dt = {:.3g} s) is below {}: the "
        "surface layer would be unstable. Fix: raise nu_min to at least {:.3g} m2/s, or refine the grid "
        "(nu_lat grows as 1/dx at a fixed compressibility budget)",
        d.tau_min, r.nu_min, dx, dt, kTauFloor, nu_needed));
  }
  if (r.nu_max > 0 && d.tau_max > r.tau_max_limit) {
    const double nu_allowed = nu_from_tau(r.tau_max_limit) * dx * dx / dt;
    throw Error(fmt::format(
        "discretisation: tau_max = {:.4g} (nu_max = {:.3g} m2/s) exceeds the limit {:.4g}: the bed's Maxwell lag "
        "(tau - 1/2) dt = {:.3g} s would exceed what the run can resolve. Fix: lower nu_max to at most {:.3g} m2/s "
        "or raise the tau limit knowingly",
        d.tau_max, r.nu_max, r.tau_max_limit, (d.tau_max - 0.5) * dt, nu_allowed));
  }
  return d;
}

GrainBounds derive_grain_bounds(const GrainBoundsRequest& r, Discretisation& d) {
  const UnitConverter& u = d.units;
  GrainBounds b;
  // Creep acts over creep_time, the Maxwell lag against the scene's own time: nu = sqrt(mu_s g H
  // c_s^2 T_s T_creep) makes creep x T_creep = lag / T_s. (A drum's time is 1/omega for both: a
  // steady flow creeps against the wall's own motion.)
  const double cs2_si = std::pow(u.dx / u.dt, 2) / 3.0;
  const double nu_window = std::sqrt(r.mu_s * r.gravity * r.bed_depth * cs2_si * r.scene_time * r.creep_time);
  const double tau_window = tau_from_nu(u.viscosity_to_lattice(nu_window));
  const double tau_cap = r.tau_max.value_or(tau_window);
  b.nu_max_requested_lat = u.viscosity_to_lattice(r.nu_max);
  d.tau_min = r.tau_min;
  d.tau_max = std::min(tau_cap, tau_from_nu(b.nu_max_requested_lat));
  if (d.tau_max <= d.tau_min)
    throw BoundRefusal(r.tau_max ? "numerics.tau_max" : "material.nu_max",
                       fmt::format("tau_max = {:.4g} is not above tau_min = {}", d.tau_max, d.tau_min),
                       "a larger nu_max or tau_max");
  // The bound may cap only the quasi-static bed, never the flowing layer: mu(I) at I = I0 under
  // the bed's depth, nu = mu(I0) d sqrt(phi g H_p) / (phi I0), must lie below it.
  const double nu_flow = 0.5 * (r.mu_s + r.mu_m) * r.d * std::sqrt(r.phi * r.gravity * r.bed_depth) / (r.phi * r.I0);
  if (r.nu_max < nu_flow)
    throw BoundRefusal("material.nu_max",
                       fmt::format("below the viscosity the flow needs: mu(I) gives {:.3g} m2/s in a layer flowing at "
                                   "I = I0 = {} under the bed's depth {:.3g} m, so the bound would cap the flowing "
                                   "layer itself and not only the quasi-static bed",
                                   nu_flow, r.I0, r.bed_depth),
                       fmt::format("a number >= {:.3g} m2/s (the default 500 caps only the bed)", nu_flow));
  d.nu_min_lat = nu_from_tau(d.tau_min), d.nu_max_lat = nu_from_tau(d.tau_max);
  const double reynolds = d.u_max_lat / d.nu_min_lat;
  if (r.fast_drum && reynolds > kCellReynoldsLimit * (1 + 1e-9))
    throw BoundRefusal(
        r.explicit_mach ? "numerics.mach_max" : "numerics.tau_min",
        fmt::format("the wall layer's cell Reynolds number u_wall / nu_min = {:.3g} in lattice units (the wall "
                    "speed {:.4g} against the viscosity floor of tau_min = {}) passes {}: drums this fast (Fr "
                    "{:.3g} >= {}) blew up from about 35 in the stability ensembles (docs/stability.md)",
                    reynolds, d.u_max_lat, d.tau_min, kCellReynoldsLimit, d.froude, kFastFroude),
        fmt::format("{}numerics.tau_min = {:.4g} or more",
                    r.explicit_mach ? fmt::format("numerics.mach_max = {:.4g} or less (or \"auto\"), or ",
                                                  d.mach * kCellReynoldsLimit / reynolds)
                                    : "",
                    tau_from_nu(d.u_max_lat / kCellReynoldsLimit)));
  b.nu_effective = u.viscosity_to_si(d.nu_max_lat);
  b.creep_rate_over_omega = r.mu_s * r.gravity * r.bed_depth / b.nu_effective * r.creep_time;
  b.lag_times_omega = b.nu_effective / cs2_si / r.scene_time;
  return b;
}

void check_fluid_tau(double nu_lat, double nu_si, const UnitConverter& u) {
  const double tau = tau_from_nu(nu_lat);
  if (tau >= kFluidTauMin) return;
  const double nu_needed = nu_from_tau(kFluidTauMin) * u.dx * u.dx / u.dt;
  throw BoundRefusal("ambient.nu",
                     fmt::format("the fluid's tau = {:.6f} (nu = {:.3g} m2/s at dx = {:.3g} m, dt = {:.3g} s) is below "
                                 "{}, the smallest that ran stably in the drum (docs/two-phase.md: 0.506 ran, 0.503 "
                                 "blew up)",
                                 tau, nu_si, u.dx, u.dt, kFluidTauMin),
                     fmt::format("at least {:.3g} m2/s on this grid; or more numerics.cells_across (the fluid's "
                                 "lattice viscosity grows as the cells across), or a larger numerics.compressibility "
                                 "(a longer dt)",
                                 nu_needed));
}

std::string Discretisation::table() const {
  const UnitConverter& u = units;
  std::string s;
  s += "--- Discretisation (derived) ---------------------------------------\n";
  s += fmt::format("dx = {:.4e} m    dt = {:.4e} s  (limited by the {})\n", u.dx, u.dt, dt_limited_by);
  s += fmt::format("lattice gravity g_lat = {:.4e}      hydrostatic compression 3 g_lat H = {:.4f}\n", g_lat,
                   hydrostatic_compression);
  s += fmt::format("largest speed u_lat = {:.4e}        Mach = {:.4f}\n", u_max_lat, mach);
  s += fmt::format("tau range [{:.6f}, {:.6g}]  (nu_lat {:.4e} .. {:.4e})\n", tau_min, tau_max, nu_min_lat, nu_max_lat);
  // The surface layer's cell Reynolds number (kCellReynoldsLimit says where it was measured).
  if (nu_min_lat > 0)
    s += fmt::format("cell Reynolds number at tau_min u_lat / nu_lat = {:.3g}{}\n", u_max_lat / nu_min_lat,
                     froude >= kFastFroude ? fmt::format(" (a fast drum: limit {})", kCellReynoldsLimit) : "");
  if (tau_max > 0.5)
    s += fmt::format("Maxwell relaxation time of the bed (tau_max - 1/2) dt = {:.4e} s\n", (tau_max - 0.5) * u.dt);
  if (froude >= 0) s += fmt::format("Froude number Fr = omega^2 R / g = {:.4e}\n", froude);
  s += "--------------------------------------------------------------------\n";
  return s;
}

}  // namespace lbm
