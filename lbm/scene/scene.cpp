#include "lbm/scene/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "lbm/colour_gradient/density_ratio.hpp"
#include "lbm/scene/scene_kinds.hpp"

namespace lbm {

using namespace scene_kinds;

namespace {

/// The grain law of the case, from the Jop-Forterre-Pouliquen parameters `m` (lattice units): its
/// well-posed range of I (rheology/well_posedness.hpp), set on the law so that the kernel counts the
/// cells outside it, and printed at start-up with its other ranges.
void well_posed_law(const Case& c, Scene& s, MuI m) {
  auto describe = [](const std::vector<InertialRange>& ranges) {
    std::string out;
    for (const InertialRange& r : ranges)
      out += fmt::format("{}{:.4g} < I < {}", out.empty() ? "" : ", ", r.lo,
                         std::isinf(r.hi) ? std::string("infinity") : fmt::format("{:.4g}", r.hi));
    return out.empty() ? std::string("nowhere") : out;
  };
  if (std::holds_alternative<MuIRegularised>(s.law)) {
    MuIRegularised r;
    r.mu_s = m.mu_s, r.mu_m = m.mu_m, r.I0 = m.I0;
    r.mu_inf = c.real("material.mu_inf");
    r.d = m.d, r.rho_p = m.rho_p;
    r = r.derived();
    s.well_posed = main_well_posed_range(r, r.I0);
    r.wp_lo = s.well_posed.lo, r.wp_hi = s.well_posed.hi;
    s.description += fmt::format(
        "rheology: partially regularised mu(I) (Barker & Gray 2017): mu = sqrt({} / ln({:.5g} / I)) below I_N1 = "
        "{:.5g}, mu_inf = {}; well posed for {} (Barker et al. 2015)\n",
        MuIRegularised::kAlpha, r.A_minus, r.I_N1, r.mu_inf, describe(well_posed_ranges(r)));
    s.law = r;
  } else {
    s.well_posed = main_well_posed_range(m, m.I0);
    m.wp_lo = s.well_posed.lo, m.wp_hi = s.well_posed.hi;
    s.description += fmt::format(
        "rheology: mu(I) (Jop, Forterre & Pouliquen 2006), well posed only for {} (Barker et al. 2015); "
        "material.model = \"mu_i_regularised\" is well posed down to I = 0\n",
        describe(well_posed_ranges(m)));
    s.law = m;
  }
}

}  // namespace

namespace scene_kinds {

double fill_below(double y, double ys) { return std::clamp(ys - (y - 0.5), 0.0, 1.0); }

std::function<LiquidState(int, int, int)> hydrostatic_liquid(std::function<double(int, int)> fill,
                                                             std::function<double(int)> surface, double g) {
  return [=](int x, int y, int) {
    const double f = fill(x, y);
    return LiquidState{f, std::exp(3 * g * std::max(0.0, surface(x) - y)), 0, 0, 0};
  };
}

std::string num(double v) { return fmt::format("{:.10g}", v); }

}  // namespace scene_kinds

std::function<ColourCell(int, int, int)> colour_gradient_initial(const Scene& sc) {
  const colour::DensityRatio density = colour::DensityRatio::of(sc.colour().setup.rho_r, sc.colour().setup.rho_b);
  const double level = sc.colour().fill_level;
  const auto share = [level](int y) { return 0.5 * (1 - std::tanh((y - level) / 2.0)); };
  const std::vector<double> p =
      density.hydrostatic_column(sc.colour().setup.grid.ny - 1, 1.0 / 3, sc.disc.g_lat, share);
  return [=](int, int y, int) {
    const auto rho = density.densities_at(share(y), p[std::size_t(y)]);
    return ColourCell{rho[0], rho[1], 0, 0, 0};
  };
}

MuI Scene::mu_i_params() const {
  if (const auto* m = std::get_if<MuI>(&law)) return *m;
  MuI m;
  if (const auto* r = std::get_if<MuIRegularised>(&law))
    m.mu_s = r->mu_s, m.mu_m = r->mu_m, m.I0 = r->I0, m.d = r->d, m.rho_p = r->rho_p, m.solve = r->solve;
  return m;
}

double segment_height(double fraction, double R) {
  // Area of the segment of height h: R^2 acos((R - h)/R) - (R - h) sqrt(2 R h - h^2).
  double lo = 0, hi = 2 * R;
  for (int k = 0; k < 200; ++k) {
    const double h = 0.5 * (lo + hi);
    const double a = R * R * std::acos((R - h) / R) - (R - h) * std::sqrt(std::max(0.0, 2 * R * h - h * h));
    (a < fraction * kPi * R * R ? lo : hi) = h;
  }
  return 0.5 * (lo + hi);
}

namespace {

/// The scene kind and the models (ambient, material, precision), with the refusals between them.
void read_models(const Case& c, Scene& s) {
  s.kind_name = c.text("scene.kind");
  const std::string& k = s.kind_name;
  s.kind = k == "drum"              ? SceneKind::kDrum
           : k == "incline"         ? SceneKind::kIncline
           : k == "column_collapse" ? SceneKind::kColumnCollapse
           : k == "dam_break"       ? SceneKind::kDamBreak
                                    : SceneKind::kTank;
  s.shape = s.kind == SceneKind::kDrum      ? Shape(DrumScene{})
            : s.kind == SceneKind::kIncline ? Shape(InclineScene{})
                                            : Shape(BoxScene{});
  const bool colour_gradient = c.text("ambient.model") == "colour_gradient";
  if (colour_gradient && s.kind != SceneKind::kDrum)
    c.refuse("ambient.model", fmt::format("the colour-gradient model is built for the drum only, not for a {}", k),
             "\"free_surface\", or scene.kind = \"drum\"");
  if (colour_gradient) s.drum().colour.emplace();
  if (colour_gradient && c.text("numerics.wall") != "half_way")
    c.refuse("numerics.wall",
             "the colour-gradient model's curved walls are half-way bounce-back (staircase) with each colour's "
             "moving-wall term; the interpolated wall is built for the free surface only",
             "\"half_way\" with ambient.model = \"colour_gradient\"");
  const std::string model = c.text("material.model");  // the law's parameters: viscosity_bound
  s.law = model == "newtonian" ? Law(Newtonian{}) : model == "mu_i_regularised" ? Law(MuIRegularised{}) : Law(MuI{});
  s.single_precision = c.text("numerics.precision") == "float";
  const double mu_s = c.real("material.mu_s"), mu_m = c.real("material.mu_m");
  if (s.mu_i() && !(mu_m > mu_s))
    c.refuse("material.mu_m", fmt::format("mu_m must exceed mu_s = {}", mu_s), fmt::format("a number > {}", mu_s));
}

/// The kind's scales (scene_kinds.hpp): the reference length, hydrostatic height, largest expected
/// speed, the depth that sets the bed's pressure, and the scene's time scale.
Scales kind_scales(const Case& c, Scene& s, double g, int N, double theta) {
  Scales sc;
  switch (s.kind) {
    case SceneKind::kDrum:
      sc = drum_scales(c, s, g);
      break;
    case SceneKind::kIncline:
      sc = incline_scales(c, s, g, theta);
      break;
    case SceneKind::kColumnCollapse:
    case SceneKind::kDamBreak:
      sc = column_scales(c, s, g, N);
      break;
    case SceneKind::kTank:
      sc = tank_scales(c, g);
      break;
  }
  return sc;
}

/// numerics.mach_max, refused past the lattice's limit and past the largest accepted value.
std::optional<double> checked_mach_max(const Case& c) {
  const std::optional<double> mach_case = c.real_or_auto("numerics.mach_max");
  if (mach_case && *mach_case > kMachLimit)
    c.refuse("numerics.mach_max",
             fmt::format("Mach {} is past the lattice's limit {}: the error of the weakly compressible model grows "
                         "as Ma^2 ({:.0f} % at {}) and the equilibrium loses positivity, so the run would go unstable "
                         "or wrong",
                         *mach_case, kMachLimit, 100 * kMachLimit * kMachLimit, kMachLimit),
             fmt::format("a number in (0, {}]: a faster drum needs no larger Mach, dt shrinks instead (\"auto\" is "
                         "usual)",
                         kMachLimit));
  if (mach_case && *mach_case > kMachMaxAccepted)
    c.refuse("numerics.mach_max",
             fmt::format("Mach {} leaves the fastest cells no margin below the lattice's limit {}: a surface's "
                         "splashes and the film at a moving wall run faster than the expected speed (past Mach 0.3 "
                         "from mach_max 0.2 in a fast drum), so the run could not be sound",
                         *mach_case, kMachLimit),
             fmt::format("a number in (0, {}]: a faster drum needs no larger Mach, dt shrinks instead (\"auto\" is "
                         "usual)",
                         kMachMaxAccepted));
  return mach_case;
}

bool fast_mu_i_drum(const Scene& s) {
  return s.kind == SceneKind::kDrum && s.froude >= kFastFroude && s.mu_i() && !s.colour_gradient();
}

/// dx and dt from the scales (units/unit_converter.hpp), for the colour gradient against the grains'
/// own sound speed.
void discretise(const Case& c, Scene& s, const Scales& sc, std::optional<double> mach_case, double rho0, double g,
                int N) {
  const double L_ref = sc.L_ref, H = sc.H, u_max = sc.u_max;
  DiscretisationRequest req;
  req.length = L_ref, req.cells = N, req.height = H, req.gravity = g, req.u_max = u_max, req.rho0 = rho0;
  req.compressibility = c.real("numerics.compressibility"), req.mach_max = mach_case.value_or(kDefaultMach);
  req.froude = s.froude;
  const bool fast_drum = fast_mu_i_drum(s);
  if (fast_drum && !mach_case) {
    req.cell_reynolds_max = kCellReynoldsAuto;
    req.nu_floor_lat = nu_from_tau(c.real("numerics.tau_min"));
  }
  if (s.colour_gradient()) {
    // Lattice density 1 is the ambient fluid's: its sound speed is the lattice's, c_s^2 = 1/3; the
    // grains' bulk, gamma times denser, has c_s^2 / gamma (colour_gradient/density_ratio.hpp). Both
    // the compressibility budget and the Mach limit are met by the grains, the slower phase.
    const double rho_a = c.real("ambient.rho");
    s.colour().density_ratio = rho0 / rho_a;
    if (s.colour().density_ratio < 1)
      c.refuse("ambient.rho",
               fmt::format("denser than the grains' bulk phi rho_p = {:.4g} kg/m3: the grains would float, and the "
                           "drum's figures read a bed at the bottom",
                           rho0),
               fmt::format("at most {:.4g} kg/m3", rho0));
    if (s.colour().density_ratio > kMaxDensityRatio)
      c.refuse("ambient.rho",
               fmt::format("the grains' bulk is {:.4g} times denser than the fluid, past the largest density ratio "
                           "accepted, {} (docs/two-phase.md: in the drum 10 and 20 ran, 30 and 100 blew up, the limit "
                           "of this model's rest-fraction equilibrium)",
                           s.colour().density_ratio, kMaxDensityRatio),
               fmt::format("at least {:.4g} kg/m3 (a liquid); air against grains needs ambient.model = "
                           "\"free_surface\"",
                           rho0 / kMaxDensityRatio));
    req.rho0 = rho_a;
    req.compressibility /= s.colour().density_ratio;
    req.mach_max /= std::sqrt(s.colour().density_ratio);
  }
  if (!s.mu_i()) req.nu_min = req.nu_max = c.real("material.nu");
  req.tau_max_limit = 1e7;
  try {
    s.disc = derive_discretisation(req);
  } catch (const CaseError&) {
    throw;
  } catch (const Error& e) {
    throw CaseError(fmt::format("{} (with {}): {}", c.locate(s.mu_i() ? "numerics.compressibility" : "material.nu"),
                                c.locate("numerics.cells_across"), e.what()));
  }
}

/// The relaxation-time bounds of a mu(I) material, and its parameters in lattice units; a
/// Newtonian material's viscosity.
void viscosity_bound(const Case& c, Scene& s, const Scales& sc, std::optional<double> mach_case, double g) {
  const double mu_s = c.real("material.mu_s"), mu_m = c.real("material.mu_m");
  const double H_p = sc.H_p, T_s = sc.T_s;
  const bool fast_drum = fast_mu_i_drum(s);
  Discretisation& d = s.disc;
  const UnitConverter& u = d.units;
  // The viscosity bound (the creep/elastic-lag window, docs/cases.md): nu_max is carried up to numerics.tau_max, whose
  // default makes the bed's creep rate and its Maxwell lag both small against the scene's time.
  if (s.mu_i()) {
    GrainBoundsRequest r;
    r.mu_s = mu_s, r.mu_m = mu_m, r.I0 = c.real("material.I0"), r.d = c.real("material.d");
    r.phi = c.real("material.phi"), r.gravity = g, r.bed_depth = H_p, r.scene_time = T_s;
    r.creep_time = s.kind == SceneKind::kDrum ? T_s : std::max(T_s, c.real("run.end_time"));
    r.tau_min = c.real("numerics.tau_min"), r.tau_max = c.real_or_auto("numerics.tau_max");
    r.nu_max = c.real("material.nu_max");
    r.fast_drum = fast_drum, r.explicit_mach = mach_case.has_value();
    GrainBounds b;
    try {
      b = derive_grain_bounds(r, d);
    } catch (const BoundRefusal& e) {
      c.refuse(e.key, e.why, e.accepted);
    }
    s.nu_max_requested_lat = b.nu_max_requested_lat;
    const double T_creep = r.creep_time, nu_eff = b.nu_effective;
    s.description += fmt::format(
        "viscosity bound: material.nu_max = {:.4g} m2/s is carried up to tau_max = {:.5g} (nu = {:.4g} m2/s{})\n",
        c.real("material.nu_max"), d.tau_max, nu_eff,
        d.tau_max < tau_from_nu(s.nu_max_requested_lat)
            ? fmt::format("; the case asks for {:.4g} m2/s, tau {:.4g}", c.real("material.nu_max"),
                          tau_from_nu(s.nu_max_requested_lat))
            : "");
    s.description += fmt::format(
        "bed window: creep rate x {:.4g} s = {:.3g}, Maxwell lag / {:.4g} s = {:.3g} (both << 1 is a "
        "rigid bed; 'auto' tau_max makes them equal)\n",
        T_creep, b.creep_rate_over_omega, T_s, b.lag_times_omega);
    MuI m;
    m.mu_s = mu_s, m.mu_m = mu_m, m.I0 = c.real("material.I0");
    m.d = u.length_to_lattice(c.real("material.d"));
    m.rho_p = 1.0 / c.real("material.phi");
    s.description += fmt::format("grain diameter d = {:.4g} cells\n", m.d);
    well_posed_law(c, s, m);
  } else {
    s.law = Newtonian{d.nu_min_lat};
  }
}

/// The solver's bounds, wall scheme and contact law, and the scene's lattice sizes.
void solver_setup(const Case& c, Scene& s, const Scales& sc, int N) {
  const Discretisation& d = s.disc;
  const UnitConverter& u = d.units;
  const double H = sc.H;
  SolverSetup& st = s.setup;
  st.kernel.bounds = {d.tau_min, d.tau_max, 1e-6 * d.g_lat * std::max(1.0, u.length_to_lattice(H))};
  st.wall_scheme = c.text("numerics.wall") == "half_way" ? WallScheme::kHalfWay : WallScheme::kBouzidi;
  st.contact.unilateral = c.text("numerics.wall_contact") == "unilateral";
  if (const auto mu_w = c.real_or_auto("material.mu_wall")) st.contact.mu_wall = *mu_w;
  st.store_tau = true;
  const double tau_bulk = c.real("numerics.tau_bulk");
  if (tau_bulk != 0 && tau_bulk <= 0.5)
    c.refuse("numerics.tau_bulk", "a relaxation time at or below 1/2 is unstable (a negative bulk viscosity)",
             "0 (the bulk mode relaxes with tau+) or a number in (0.5, 10]; 1 is usual");
  st.kernel.tau_bulk = tau_bulk;

  s.ref_length = N;
  s.height = u.length_to_lattice(H);
}

/// The kind's box, walls, body force and initial liquid (scene_kinds.hpp).
void place(const Case& c, Scene& s, int N, double theta, const Scales& sc) {
  switch (s.kind) {
    case SceneKind::kDrum:
      place_drum(c, s, N);
      break;
    case SceneKind::kIncline:
      place_incline(c, s, N, theta);
      break;
    case SceneKind::kColumnCollapse:
    case SceneKind::kDamBreak:
      place_column(c, s, N, sc);
      break;
    case SceneKind::kTank:
      place_tank(c, s, N, sc);
      break;
  }
}

/// The run's length, its outputs and its mass-drift bound, in steps.
void run_length(const Case& c, Scene& s) {
  const UnitConverter& u = s.disc.units;
  const double end = c.real("run.end_time"), every = c.real("run.output_interval");
  if (every > end)
    c.refuse("run.output_interval", fmt::format("longer than the run (run.end_time = {} s)", end),
             fmt::format("at most {} s", end));
  s.steps = std::max(1L, std::lround(u.time_to_lattice(end)));
  s.output_every = std::clamp(std::lround(u.time_to_lattice(every)), 1L, s.steps);
  s.output_steps = std::max(1.0, u.time_to_lattice(every));
  // Mass is conserved to round-off: double keeps it to ~1e-14 per 1e6 steps, float to ~1e-7
  // (docs/stability.md); "auto" stops a run at 1e4 times what round-off gives.
  s.mass_drift_max = c.real_or_auto("numerics.mass_drift_max").value_or(s.single_precision ? 1e-6 : 1e-10);
  if (c.flag("run.until_steady") && (s.kind != SceneKind::kDrum || c.real("drum.omega") == 0))
    c.refuse("run.until_steady", "a steady state is detected from the drum's angle of repose only",
             "false, or scene.kind = \"drum\" with omega != 0");
}

/// The lattice values of the resolved case ([derived] of case.resolved.toml).
void derived_values(Scene& s) {
  const Discretisation& d = s.disc;
  const UnitConverter& u = d.units;
  const SolverSetup& st = s.setup;
  const double gl = d.g_lat;
  s.derived = {{"dx_m", num(u.dx)},
               {"dt_s", num(u.dt)},
               {"dt_limited_by", fmt::format("\"{}\"", d.dt_limited_by)},
               {"steps", num(double(s.steps))},
               {"output_every_steps", num(double(s.output_every))},
               {"grid", fmt::format("[{}, {}, {}]", st.grid.nx, st.grid.ny, st.grid.nz)},
               {"gravity_lattice", num(gl)},
               {"hydrostatic_compression", num(d.hydrostatic_compression)},
               {"mach", num(d.mach)},
               {"tau_min", num(d.tau_min)},
               {"tau_max", num(d.tau_max)},
               {"nu_max_effective_m2_s", num(u.viscosity_to_si(d.nu_max_lat))},
               {"froude", s.froude >= 0 ? num(s.froude) : "nan"}};
  if (s.mu_i()) s.derived.push_back({"grain_diameter_cells", num(s.mu_i_params().d)});
  if (s.colour_gradient()) {
    s.derived.push_back({"density_ratio", num(s.colour().density_ratio)});
    s.derived.push_back({"fluid_tau", num(tau_from_nu(s.colour().setup.nu_b))});
    s.derived.push_back({"grain_mach", num(s.colour().heavy_mach)});
    s.derived.push_back({"grain_hydrostatic_compression", num(s.colour().heavy_compression)});
  }
}

}  // namespace

Scene build_scene(const Case& c) {
  Scene s;
  read_models(c, s);
  const double g = c.real("scene.gravity");
  const int N = int(c.integer("numerics.cells_across"));
  const double theta = c.real("scene.incline_deg") * kPi / 180;
  const double rho0 = s.mu_i() ? c.real("material.phi") * c.real("material.rho_p") : c.real("material.rho");
  const Scales sc = kind_scales(c, s, g, N, theta);
  const std::optional<double> mach_case = checked_mach_max(c);
  discretise(c, s, sc, mach_case, rho0, g, N);
  viscosity_bound(c, s, sc, mach_case, g);
  solver_setup(c, s, sc, N);
  place(c, s, N, theta, sc);
  run_length(c, s);
  derived_values(s);
  return s;
}

}  // namespace lbm
