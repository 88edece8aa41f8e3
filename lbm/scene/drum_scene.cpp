/// \brief The drum scene (scene.kind = "drum"): a cylinder of drum.radius turning at drum.omega,
/// axially periodic or between end walls, filled to drum.fill, in the lab frame or in its own
/// (drum.frame); with ambient.model = "colour_gradient" its grains in a resolved fluid.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "lbm/scene/scene_kinds.hpp"

namespace lbm::scene_kinds {

namespace {

/// The colour-gradient set-up of a drum whose lattice, walls and rheology are built (place_drum):
/// the fluid's viscosity, checked against the smallest tau that ran stably, and the grains'
/// bounds, which keep their dynamic viscosity at least the fluid's.
void colour_gradient_drum(const Case& c, Scene& s) {
  const UnitConverter& u = s.disc.units;
  const double gamma = s.colour().density_ratio;
  ColourGradientSetup& cg = s.colour().setup;
  cg.grid = s.setup.grid;
  cg.walls = s.setup.walls;
  cg.gravity = {0, -s.disc.g_lat, 0};
  cg.rho_r = gamma, cg.rho_b = 1;
  cg.nu_b = u.viscosity_to_lattice(c.real("ambient.nu"));
  try {
    check_fluid_tau(cg.nu_b, c.real("ambient.nu"), u);
  } catch (const BoundRefusal& e) {
    c.refuse(e.key, e.why, e.accepted);
  }
  if (s.mu_i()) {
    GrainRheology gr;
    gr.mu_i = s.mu_i_params();
    gr.mu_i.rho_p = gamma / c.real("material.phi");
    gr.bounds = s.setup.kernel.bounds;
    gr.bounds.tau_min = grain_tau_min_in_fluid(gr.bounds.tau_min, cg.nu_b, gamma);
    gr.centre = s.drum().centre;
    cg.grains = gr;
    s.disc.tau_min = gr.bounds.tau_min;
  } else {
    cg.nu_r = std::get<Newtonian>(s.law).nu;
  }
  const double H = s.height;
  s.colour().heavy_compression = 3 * gamma * s.disc.g_lat * H;
  s.colour().heavy_mach = s.disc.mach * std::sqrt(gamma);
  s.description += fmt::format(
      "ambient: colour gradient, fluid {:.4g} kg/m3 and {:.4g} m2/s (tau {:.5f}); density ratio grains/fluid {:.4g}; "
      "the grains' sound speed c_s / {:.4g}: their hydrostatic compression 3 gamma g_lat H = {:.4f}, Mach {:.4f}; "
      "walls half-way\n",
      c.real("ambient.rho"), c.real("ambient.nu"), tau_from_nu(cg.nu_b), gamma, std::sqrt(gamma),
      s.colour().heavy_compression, s.colour().heavy_mach);
}

}  // namespace

Scales drum_scales(const Case& c, Scene& s, double g) {
  Scales r;
  double &L_ref = r.L_ref, &H = r.H, &u_max = r.u_max, &H_p = r.H_p, &T_s = r.T_s;
  const double R = c.real("drum.radius"), w = c.real("drum.omega");
  L_ref = 2 * R, H = 2 * R, u_max = std::abs(w) * R, H_p = R;
  T_s = w != 0 ? 1 / std::abs(w) : std::sqrt(2 * R / g);
  s.froude = w * w * R / g;
  return r;
}

void place_drum(const Case& c, Scene& s, int N) {
  const UnitConverter& u = s.disc.units;
  const double gl = s.disc.g_lat;
  SolverSetup& st = s.setup;
  const double R = 0.5 * N;
  const bool walls = c.text("drum.axial") == "walls";
  const int nz_fluid = std::max(1, int(std::lround(u.length_to_lattice(c.real("drum.length")))));
  st.grid = {N + 4, N + 4, walls ? nz_fluid + 2 : nz_fluid};
  s.drum().centre = Vec3(0.5 * (st.grid.nx - 1), 0.5 * (st.grid.ny - 1), 0.0);
  s.drum().radius = R;
  s.drum().omega = u.velocity_to_lattice(c.real("drum.omega") * c.real("drum.radius")) / R;
  s.spin_up_steps = u.time_to_lattice(c.real("drum.spin_up"));
  // In the drum's own frame the walls are at rest and the frame turns instead
  // (collision/body_force.hpp RotatingFrame).
  const bool rotating = c.text("drum.frame") == "rotating";
  const auto spin =
      rotating ? std::function<Vec3(const Vec3&)>(zero_velocity) : rotating_about_z(s.drum().centre, s.drum().omega);
  if (rotating) {
    st.frame.omega = s.drum().omega, st.frame.spin_up_steps = s.spin_up_steps;
    st.frame.cx = s.drum().centre.x(), st.frame.cy = s.drum().centre.y();
    st.frame.g[1] = -gl;
  }
  st.walls = {cylinder_inner_wall(s.drum().centre, R, spin)};
  if (walls) {
    st.walls.push_back(plane_wall(Vec3(0, 0, 0.5), Vec3(0, 0, 1), spin));
    st.walls.push_back(plane_wall(Vec3(0, 0, st.grid.nz - 1.5), Vec3(0, 0, -1), spin));
  }
  st.kernel.ay = -gl;
  const double fill = c.real("drum.fill");
  const double ys = fill >= 1 ? s.drum().centre.y() + R + 1 : s.drum().centre.y() - R + segment_height(fill, R);
  const Vec3 ctr = s.drum().centre;
  // At rest in the lab; in the drum's frame after an impulsive start that is -omega x r.
  const double w0 = rotating && !(s.spin_up_steps > 0) ? s.drum().omega : 0.0;
  s.initial = [=](int x, int y, int) {
    return LiquidState{fill >= 1 ? 1.0 : fill_below(y, ys),
                       std::exp(3 * gl * std::max(0.0, std::min(ys, ctr.y() + R) - y)), w0 * (y - ctr.y()),
                       -w0 * (x - ctr.x()), 0};
  };
  s.description += fmt::format(
      "drum: R = {} cells, omega = {:.4e} /step ({} steps per revolution), {} axially\n", R, s.drum().omega,
      s.drum().omega != 0 ? fmt::format("{:.0f}", 2 * kPi / std::abs(s.drum().omega)) : "no",
      walls ? fmt::format("{} cells between end walls", nz_fluid) : fmt::format("periodic, {} cells", nz_fluid));
  s.colour().fill_level = std::min(ys, s.drum().centre.y() + R + 2);
  if (rotating && s.colour_gradient())
    c.refuse("drum.frame", "the drum's own frame is built for the free surface only",
             "\"lab\" with ambient.model = \"colour_gradient\"");
  if (rotating) s.description += "frame: the drum's own (its wall at rest; outputs turned back to the lab frame)\n";
  if (s.colour_gradient()) colour_gradient_drum(c, s);
}

}  // namespace lbm::scene_kinds
