/// \brief The fields of a free-surface snapshot in SI (fill, velocity, pressure, inertial number,
/// viscosity, shear rate, flags) over a block of a solver's cells: the whole box of a serial run,
/// or a rank's owned block, written as one piece of the snapshot (run/ranks.hpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "lbm/io/vti_writer.hpp"
#include "lbm/run/run_support.hpp"
#include "lbm/scene/scene.hpp"

namespace lbm::run {

/// The cells [lo, lo + n) of solver `s` (local coordinates), x fastest; `shear` and `pressure`
/// are the solver's per-cell outputs of the last step.
template <class Solver, class T>
std::vector<io::CellArray> snapshot_arrays(const Solver& s, const T* shear, const T* pressure, const Scene& sc,
                                           std::array<int, 3> lo, std::array<int, 3> n) {
  const UnitConverter& u = sc.disc.units;
  const std::size_t cells = std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]);
  io::CellArray fill{"fill", 1, {}}, vel{"velocity", 3, {}}, p{"pressure", 1, {}}, inr{"inertial_number", 1, {}},
      nu{"viscosity", 1, {}}, gd{"shear_rate", 1, {}}, flags{"flags", 1, {}};
  for (auto* a : {&fill, &p, &inr, &nu, &gd, &flags}) a->values.reserve(cells);
  vel.values.reserve(3 * cells);
  const T* tau = s.tau_field();
  const Grid& g = s.grid();
  for (int z = lo[2]; z < lo[2] + n[2]; ++z)
    for (int y = lo[1]; y < lo[1] + n[1]; ++y)
      for (int x = lo[0]; x < lo[0] + n[0]; ++x) {
        const index_t c = g.index(x, y, z);
        const bool liquid = s.flags().is_liquid(c);
        const Macro m = liquid ? s.macro(c) : Macro{1, 0, 0, 0};
        fill.values.push_back(float(s.surface().fill[std::size_t(c)]));
        vel.values.insert(vel.values.end(), {float(u.velocity_to_si(m.ux)), float(u.velocity_to_si(m.uy)),
                                             float(u.velocity_to_si(m.uz))});
        const double P = liquid ? std::max(0.0, double(pressure[std::size_t(c)])) : 0.0;
        const double rate = liquid ? double(shear[std::size_t(c)]) : 0.0;
        p.values.push_back(float(u.pressure_to_si(P)));
        gd.values.push_back(float(u.shear_rate_to_si(rate)));
        const double t = liquid && tau ? double(tau[c]) : 0.5;
        nu.values.push_back(float(u.viscosity_to_si((t - 0.5) / 3.0)));
        double I = 0;
        if (sc.mu_i && liquid && P > 0) I = sc.mu_i_params.d * rate / std::sqrt(P / sc.mu_i_params.rho_p);
        inr.values.push_back(float(I));
        flags.values.push_back(float(s.flags()[c]));
      }
  std::vector<io::CellArray> arrays;  // moved, not copied: a snapshot is ~9 floats per cell
  for (io::CellArray* a : {&fill, &vel, &p, &inr, &nu, &gd, &flags}) arrays.push_back(std::move(*a));
  return arrays;
}

/// The geometry of the whole box's snapshot (SI; the corner of cell (0, 0, 0)).
inline io::ImageGeometry snapshot_geometry(const Scene& sc) {
  const Grid& g = sc.setup.grid;
  const double dx = sc.disc.units.dx;
  const Vec3 o = scene_position(sc, 0, 0, 0);
  return io::ImageGeometry{g.nx, g.ny, g.nz, dx, {o.x() - 0.5 * dx, o.y() - 0.5 * dx, o.z() - 0.5 * dx}};
}

}  // namespace lbm::run
