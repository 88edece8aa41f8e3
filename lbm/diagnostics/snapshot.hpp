/// \brief The fields of a free-surface snapshot in SI (fill, velocity, pressure, inertial number,
/// viscosity, shear rate, flags) over a block of a solver's cells: the whole box of a serial run,
/// or a rank's owned block, written as one piece of the snapshot (run/ranks.hpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "lbm/diagnostics/lab_frame.hpp"
#include "lbm/io/vti_writer.hpp"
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
  const MuI grains = sc.mu_i_params();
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
        nu.values.push_back(float(u.viscosity_to_si(nu_from_tau(t))));
        double I = 0;
        if (sc.mu_i() && liquid && P > 0) I = grains.d * rate / std::sqrt(P / grains.rho_p);
        inr.values.push_back(float(I));
        flags.values.push_back(float(s.flags()[c]));
      }
  std::vector<io::CellArray> arrays;  // moved, not copied: a snapshot is ~9 floats per cell
  for (io::CellArray* a : {&fill, &vel, &p, &inr, &nu, &gd, &flags}) arrays.push_back(std::move(*a));
  return arrays;
}

/// The arrays of snapshot_arrays (the whole box of a drum solved in its own frame) in the lab frame
/// (diagnostics/lab_frame.hpp): each lab cell takes the bilinear mean of the four cells around its point
/// of the lattice, over the liquid ones (over all four for the fill), its flag from them, and its
/// velocity turned back with the frame's motion added (`omega_si` in rad/s, `dx` in m).
inline std::vector<io::CellArray> lab_frame_arrays(const std::vector<io::CellArray>& arrays, const LabFrameMap& map,
                                                   const FlagField& flags, double omega_si, double dx) {
  const Grid& g = flags.grid();
  std::vector<io::CellArray> out;
  for (const io::CellArray& a : arrays) out.push_back(io::CellArray{a.name, a.components, {}});
  for (io::CellArray& a : out) a.values.assign(std::size_t(g.size()) * std::size_t(a.components), 0.0f);
  for (index_t c = 0; c < g.size(); ++c) {
    const auto& m = map[c];
    double wl = 0, fill = 0;
    bool all_fluid = true;
    for (int k = 0; k < 4; ++k) {
      all_fluid = all_fluid && flags.is_fluid(m.src[k]);
      if (flags.is_liquid(m.src[k])) wl += m.w[k];
    }
    for (std::size_t a = 0; a < arrays.size(); ++a) {
      const io::CellArray& in = arrays[a];
      io::CellArray& o = out[a];
      const int nc = in.components;
      if (in.name == "flags") continue;
      for (int comp = 0; comp < nc; ++comp) {
        double v = 0;
        for (int k = 0; k < 4; ++k)
          if (flags.is_liquid(m.src[k])) v += m.w[k] * in.values[std::size_t(m.src[k]) * nc + comp];
        o.values[std::size_t(c) * nc + comp] = float(in.name == "fill" || !(wl > 0) ? v : v / wl);
      }
      if (in.name == "fill") fill = o.values[std::size_t(c)];
      if (in.name == "velocity" && wl > 0) {
        double vx = o.values[std::size_t(c) * 3] - omega_si * m.ry * dx,
               vy = o.values[std::size_t(c) * 3 + 1] + omega_si * m.rx * dx;
        map.to_lab(vx, vy);
        o.values[std::size_t(c) * 3] = float(vx), o.values[std::size_t(c) * 3 + 1] = float(vy);
      }
    }
    for (std::size_t a = 0; a < arrays.size(); ++a)
      if (arrays[a].name == "flags")
        out[a].values[std::size_t(c)] = float(flags.is_wall(c)                 ? kWall
                                              : (all_fluid && fill > 1 - 1e-6) ? kFluid
                                              : fill > 0                       ? kInterface
                                                                               : kGas);
  }
  return out;
}

}  // namespace lbm::run
