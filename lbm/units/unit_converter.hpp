/// \brief SI <-> lattice conversion and the choice of the time step.
///
/// Lattice units live only inside the solver: dx = dt = 1 and the reference density rho_0 = 1
/// stands for the bulk density of the material. A conversion is fixed by (dx, dt, rho_0) in SI.
///
/// The time step. In a weakly compressible LBM hydrostatic pressure is
/// carried by density: across a height H, Delta rho / rho_0 = g_lat H_lat / c_s^2. Given a
/// compressibility budget eps over the reference height H, 3 g_lat H_lat = eps gives
///     dt_comp = dx sqrt(eps / (3 g H)),
/// and the Mach limit on the largest expected speed u_max gives
///     dt_mach = Ma_max c_s dx / u_max.
/// With a viscosity floor fixed in lattice units (tau_min of a mu(I) scene), a bound Re on the cell
/// Reynolds number u_max,lat / nu_min,lat gives
///     dt_Re = Re nu_min,lat dx / u_max.
/// dt is the smallest of them. For a drum the two constraints coincide up to the Froude number:
/// Ma^2 = Fr eps / 2 at u_max = omega R, H = 2R.
#pragma once

#include <string>

namespace lbm {

/// The lattice's Mach limit: the error of the weakly compressible model grows as Ma^2 (9 % here)
/// and the equilibrium nears losing positivity. The set-up refuses a larger numerics.mach_max; a run
/// whose speed passes it is reported as not sound (run/runner.cpp).
inline constexpr double kMachLimit = 0.3;

/// The largest numerics.mach_max accepted. The expected speed is not the largest: a surface's
/// splashes and the film a wall carries run faster. In the stability suite's fastest drum (Fr 14,
/// 32 cells across) the fastest cell reached Mach 0.127, 0.166 at mach_max 0.1 and 0.15 (the run
/// sound), but 0.332 and 0.319 at 0.2 and 0.25, past the lattice's limit: such a run cannot be sound.
inline constexpr double kMachMaxAccepted = 0.15;

/// numerics.mach_max = "auto": the Mach number of the largest expected speed, unless the cell
/// Reynolds number bound asks for a smaller time step.
inline constexpr double kDefaultMach = 0.1;

/// The wall layer's cell Reynolds number u_max,lat / nu_min,lat of a fast drum: the wall speed
/// against the viscosity floor (tau_min) in lattice units. Where the drum throws its grains at the
/// wall and carries them round at the wall's speed with little pressure (Fr >= kFastFroude: the
/// ring and the films of the cataracting and centrifuging drums), the layer that touches the moving
/// wall sits at tau_min. In the stability ensembles of those drums no run at 21.7 or below blew up
/// (48 runs), 1 of 6 at 34.6, 3 of 6 at 43 and 6 of 6 at 87 (docs/stability.md); a slower drum's
/// wall touches the deep bed, far above tau_min, and the cascading drum at Fr 0.17 ran sound at 346.
/// So a fast drum whose explicit numerics.mach_max (or tau_min) passes kCellReynoldsLimit is
/// refused, and "auto" keeps it at or below kCellReynoldsAuto, so that time steps 10 % longer stay
/// inside the limit too.
inline constexpr double kFastFroude = 0.5;
inline constexpr double kCellReynoldsLimit = 25;
inline constexpr double kCellReynoldsAuto = kCellReynoldsLimit / 1.5;

/// The relaxation time of a lattice viscosity, and back: nu = c_s^2 (tau - 1/2), c_s^2 = 1/3
/// (lattice units).
constexpr double tau_from_nu(double nu_lattice) { return 0.5 + 3.0 * nu_lattice; }
constexpr double nu_from_tau(double tau) { return (tau - 0.5) / 3.0; }

struct UnitConverter {
  double dx = 1, dt = 1, rho0 = 1;  ///< m, s, kg/m^3

  double length_to_lattice(double l) const { return l / dx; }
  double time_to_lattice(double t) const { return t / dt; }
  double velocity_to_lattice(double u) const { return u * dt / dx; }
  double velocity_to_si(double u) const { return u * dx / dt; }
  double viscosity_to_lattice(double nu) const { return nu * dt / (dx * dx); }
  double viscosity_to_si(double nu) const { return nu * dx * dx / dt; }
  double acceleration_to_lattice(double a) const { return a * dt * dt / dx; }
  /// Pressure and stress: rho0 dx^2 / dt^2 per lattice unit.
  double pressure_to_lattice(double p) const { return p * dt * dt / (rho0 * dx * dx); }
  double pressure_to_si(double p) const { return p * rho0 * dx * dx / (dt * dt); }
  double shear_rate_to_si(double g) const { return g / dt; }
  double shear_rate_to_lattice(double g) const { return g * dt; }
};

/// What the discretisation is derived from (SI).
struct DiscretisationRequest {
  double length = 0.2;            ///< the length resolved by `cells`, m (drum diameter)
  int cells = 64;                 ///< cells across `length`
  double height = 0.2;            ///< the height of the hydrostatic column, m
  double gravity = 9.81;          ///< |g|, m/s^2
  double u_max = 0.0;             ///< largest expected speed, m/s (drum: omega R)
  double rho0 = 1476.0;           ///< bulk density, kg/m^3
  double compressibility = 0.03;  ///< eps: allowed hydrostatic density variation over `height`
  double mach_max = 0.1;          ///< largest allowed u_max / c_s
  double nu_min = 0.0;            ///< smallest kinematic viscosity the run needs, m^2/s
  double nu_max = 0.0;            ///< largest, m^2/s (the numerical cap)
  double tau_max_limit = 1e4;     ///< largest tau accepted (Maxwell lag / accuracy)
  double froude = -1.0;           ///< omega^2 R / g when the scene has one (< 0: none)
  /// If > 0: the time step keeps u_max,lat / nu_floor_lat at or below this (the viscosity floor is
  /// fixed in lattice units, nu_floor_lat = (tau_min - 1/2) / 3, so the number grows with dt).
  double cell_reynolds_max = 0.0;
  double nu_floor_lat = 0.0;
};

/// The derived lattice and the figures printed at start-up.
struct Discretisation {
  UnitConverter units;
  double g_lat = 0, u_max_lat = 0, mach = 0, hydrostatic_compression = 0;
  double tau_min = 0.5, tau_max = 0.5, nu_min_lat = 0, nu_max_lat = 0;
  double dt_compressibility = 0, dt_mach = 0, dt_reynolds = 0;
  const char* dt_limited_by = "";
  double froude = -1.0;

  /// The start-up table (one quantity per line, SI and lattice side by side).
  std::string table() const;
};

/// Derives dx, dt and the lattice figures; throws lbm::Error, naming the quantity, its value, the
/// limit and the fix, for parameters that cannot be stable or accurate.
Discretisation derive_discretisation(const DiscretisationRequest& r);

}  // namespace lbm
