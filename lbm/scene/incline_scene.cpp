/// \brief The incline scene (scene.kind = "incline"): a layer of scene.depth on a slope of
/// scene.incline_deg, periodic along it, under a lid; the Bagnold flow of a mu(I) material.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "lbm/scene/scene_kinds.hpp"

namespace lbm::scene_kinds {

Scales incline_scales(const Case& c, const Scene& s, double g, double theta) {
  const double mu_s = c.real("material.mu_s"), mu_m = c.real("material.mu_m");
  Scales r;
  double &L_ref = r.L_ref, &H = r.H, &u_max = r.u_max, &H_p = r.H_p, &T_s = r.T_s;
  const double h = c.real("scene.depth");
  L_ref = h, H = h, H_p = h, T_s = std::sqrt(h / g);
  if (s.mu_i()) {
    if (std::tan(theta) >= mu_m)
      c.refuse("scene.incline_deg",
               fmt::format("tan(theta) = {:.4f} >= mu_m = {}: the layer accelerates for ever (no steady flow)",
                           std::tan(theta), mu_m),
               fmt::format("a slope below atan(mu_m) = {:.2f} degrees", std::atan(mu_m) * 180 / kPi));
    const double I = std::max(0.0, c.real("material.I0") * (std::tan(theta) - mu_s) / (mu_m - std::tan(theta)));
    u_max = (2.0 / 3.0) * I / c.real("material.d") * std::sqrt(c.real("material.phi") * g * std::cos(theta)) *
            std::pow(h, 1.5);
  } else {
    u_max = g * std::sin(theta) * h * h / (2 * c.real("material.nu"));
  }
  return r;
}

void place_incline(const Case&, Scene& s, int N, double theta) {
  const double gl = s.disc.g_lat;
  SolverSetup& st = s.setup;
  const int h = N, ny = h + 8;
  st.grid = {1, ny, 1};
  st.walls = {plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0)), plane_wall(Vec3(0, ny - 1.5, 0), Vec3(0, -1, 0))};
  st.wall_scheme = WallScheme::kHalfWay;
  st.kernel.ax = gl * std::sin(theta), st.kernel.ay = -gl * std::cos(theta);
  s.incline().theta = theta;
  const double ys = 0.5 + h, gn = gl * std::cos(theta);
  s.initial = hydrostatic_liquid([=](int, int y) { return fill_below(y, ys); }, [=](int) { return ys; }, gn);
  s.description +=
      fmt::format("incline: {:.2f} degrees, depth {} cells, periodic along the slope\n", theta * 180 / kPi, h);
}

}  // namespace lbm::scene_kinds
