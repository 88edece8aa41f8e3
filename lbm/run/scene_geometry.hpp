/// \brief Where a scene's cells and walls are in SI (the snapshots' coordinates and geometry), and
/// the walls' spin-up.
#pragma once

#include <algorithm>

#include "lbm/case/case.hpp"
#include "lbm/io/vti_writer.hpp"
#include "lbm/scene/scene.hpp"

namespace lbm::run {

/// The SI position of cell (x, y, z), the snapshots' coordinates: from the drum's axis, or from
/// the back wall and floor of a box.
Vec3 scene_position(const Scene& sc, int x, int y, int z);

/// The geometry of the whole box's snapshot (SI; the corner of cell (0, 0, 0)).
inline io::ImageGeometry snapshot_geometry(const Scene& sc) {
  const Grid& g = sc.setup.grid;
  const double dx = sc.disc.units.dx;
  const Vec3 o = scene_position(sc, 0, 0, 0);
  return io::ImageGeometry{g.nx, g.ny, g.nz, dx, {o.x() - 0.5 * dx, o.y() - 0.5 * dx, o.z() - 0.5 * dx}};
}

/// The walls' speed at `step` as a fraction of the scene's (the spin-up ramp; 1 without one).
inline double wall_speed(const Scene& sc, long step) {
  return sc.spin_up_steps > 0 ? std::min(1.0, double(step) / sc.spin_up_steps) : 1.0;
}
/// The walls once, for ParaView (SI, the snapshots' coordinates): the drum's cylinder (and end
/// walls), or the planes of a box.
io::SurfaceMesh wall_mesh(const Case& c, const Scene& sc);

}  // namespace lbm::run
