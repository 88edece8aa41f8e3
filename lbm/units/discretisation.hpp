/// \brief The discretisation of a case, and every bound on its relaxation times, derived and
/// refused in one place: dx and dt, the Newtonian tau, a grain law's tau range (the viscosity floor
/// tau_min, the bed's cap tau_max), a colour-gradient fluid's tau.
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

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include "lbm/core/error.hpp"
#include "lbm/units/unit_converter.hpp"

namespace lbm {

/// The lattice's Mach limit: the error of the weakly compressible model grows as Ma^2 (9 % here)
/// and the equilibrium nears losing positivity. The set-up refuses a larger numerics.mach_max; a run
/// whose speed passes it is reported as not sound (run/free_surface_run_impl.hpp).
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

/// A bound a case's values cannot meet: the case key to name, why, and what would be accepted
/// (the set-up turns it into the case file's refusal, Case::refuse).
struct BoundRefusal : Error {
  std::string key, why, accepted;
  BoundRefusal(std::string k, std::string w, std::string a)
      : Error(k + ": " + w), key(std::move(k)), why(std::move(w)), accepted(std::move(a)) {}
};

/// What a grain law's (mu(I)) relaxation-time range is derived from (SI, except tau).
struct GrainBoundsRequest {
  double mu_s = 0.39, mu_m = 0.55, I0 = 0.279;  ///< the law
  double d = 1e-3, phi = 0.6;                   ///< grain diameter (m), solid fraction
  double gravity = 9.81;
  double bed_depth = 0.1;         ///< the depth that sets the bed's pressure, m
  double scene_time = 1;          ///< the scene's own time scale (a drum's 1/omega), s
  double creep_time = 1;          ///< the time the bed creeps over (the longer of it and the run), s
  double tau_min = 0.5;           ///< numerics.tau_min: the viscosity floor
  std::optional<double> tau_max;  ///< numerics.tau_max, or "auto": the creep/lag window
  double nu_max = 500;            ///< material.nu_max, m2/s
  /// A fast drum (Fr >= kFastFroude): its wall layer's cell Reynolds number at tau_min is refused past
  /// kCellReynoldsLimit, naming numerics.mach_max if the case set it, else numerics.tau_min.
  bool fast_drum = false, explicit_mach = false;
};

/// The figures of a grain law's bounds beyond the discretisation's tau range.
struct GrainBounds {
  double nu_max_requested_lat = 0;                        ///< material.nu_max in lattice units (before the tau_max cap)
  double nu_effective = 0;                                ///< the bed's viscosity at tau_max, m2/s
  double creep_rate_over_omega = 0, lag_times_omega = 0;  ///< the creep/elastic-lag window
};

/// Sets d.tau_min, d.tau_max and their lattice viscosities for a grain law: tau_max is the smaller
/// of material.nu_max's tau and numerics.tau_max (auto: the tau at which the bed's creep over
/// creep_time equals its Maxwell lag against scene_time). Throws BoundRefusal for a range that is
/// empty, a cap below the flowing layer's own viscosity, or a fast drum's wall layer past the cell
/// Reynolds limit.
GrainBounds derive_grain_bounds(const GrainBoundsRequest& r, Discretisation& d);

/// The fluid of a colour-gradient drum (lattice viscosity nu_lat, nu_si m2/s as the case gave it):
/// throws BoundRefusal naming ambient.nu below tau kFluidTauMin.
void check_fluid_tau(double nu_lat, double nu_si, const UnitConverter& u);
/// The smallest tau of a colour-gradient drum's grains, gamma times denser than the fluid of
/// lattice viscosity nu_b: their dynamic viscosity at least the fluid's.
inline double grain_tau_min_in_fluid(double tau_min, double nu_b, double gamma) {
  return std::max(tau_min, 0.5 + 3 * nu_b / gamma);
}

/// The largest density ratio (grains' bulk / fluid) and the smallest fluid tau the colour-gradient
/// drum accepts (docs/two-phase.md, the stability scan: 10 has the longest record, 20 ran half a
/// revolution, 30 blew up; tau 0.506 ran, 0.503 blew up): the set-up refuses beyond.
inline constexpr double kMaxDensityRatio = 10;
inline constexpr double kFluidTauMin = 0.505;

}  // namespace lbm
