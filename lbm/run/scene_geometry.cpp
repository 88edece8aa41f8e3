#include "lbm/run/scene_geometry.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <variant>

namespace lbm::run {

Vec3 scene_position(const Scene& sc, int x, int y, int z) {
  // The origin: a drum's axis, a box's back wall and floor, an incline's first cell.
  const Vec3 o = std::visit(
      [](const auto& k) -> Vec3 {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, DrumScene>) return Vec3(k.centre.x(), k.centre.y(), 0);
        if constexpr (std::is_same_v<K, BoxScene>) return Vec3(k.back_wall_x - 0.5, k.floor_y - 0.5, 0);
        return Vec3::Zero();
      },
      sc.shape);
  const double dx = sc.disc.units.dx;
  return Vec3((x - o.x()) * dx, (y - o.y()) * dx, z * dx);
}

io::SurfaceMesh wall_mesh(const Case& cs, const Scene& sc) {
  io::SurfaceMesh m;
  const Grid& g = sc.setup.grid;
  const double dx = sc.disc.units.dx;
  const Vec3 o = scene_position(sc, 0, 0, 0);
  auto at = [&](double x, double y, double z) {
    return std::array<double, 3>{o.x() + x * dx, o.y() + y * dx, o.z() + z * dx};
  };
  const bool end_walls = sc.kind == SceneKind::kDrum && cs.text("drum.axial") == "walls";
  const double z0 = end_walls ? 0.5 : -0.5, z1 = end_walls ? g.nz - 1.5 : g.nz - 0.5;
  auto quad = [&](std::array<double, 3> a, std::array<double, 3> b, std::array<double, 3> c, std::array<double, 3> d) {
    const int k = int(m.points.size());
    m.points.insert(m.points.end(), {a, b, c, d});
    m.quads.push_back({k, k + 1, k + 2, k + 3});
  };
  if (sc.kind == SceneKind::kDrum) {
    const int n = 128;
    const Vec3& c = sc.drum().centre;
    for (int k = 0; k < n; ++k) {
      const double a0 = 2 * std::numbers::pi * k / n, a1 = 2 * std::numbers::pi * (k + 1) / n;
      const double x0 = c.x() + sc.drum().radius * std::cos(a0), y0 = c.y() + sc.drum().radius * std::sin(a0);
      const double x1 = c.x() + sc.drum().radius * std::cos(a1), y1 = c.y() + sc.drum().radius * std::sin(a1);
      quad(at(x0, y0, z0), at(x1, y1, z0), at(x1, y1, z1), at(x0, y0, z1));
      if (end_walls)
        for (double z : {z0, z1}) quad(at(c.x(), c.y(), z), at(x0, y0, z), at(x1, y1, z), at(c.x(), c.y(), z));
    }
    return m;
  }
  const double xa = 0.5, xb = g.nx - 1.5, ya = 0.5, yb = g.ny - 1.5;
  if (sc.kind == SceneKind::kIncline) {  // periodic along x: the base and the lid
    for (double y : {ya, yb}) quad(at(-0.5, y, z0), at(0.5, y, z0), at(0.5, y, z1), at(-0.5, y, z1));
    return m;
  }
  for (double y : {ya, yb}) quad(at(xa, y, z0), at(xb, y, z0), at(xb, y, z1), at(xa, y, z1));
  for (double x : {xa, xb}) quad(at(x, ya, z0), at(x, yb, z0), at(x, yb, z1), at(x, ya, z1));
  return m;
}

}  // namespace lbm::run
