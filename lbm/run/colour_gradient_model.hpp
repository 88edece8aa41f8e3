/// \brief The colour-gradient model (grains and an ambient fluid both resolved,
/// solver/colour_gradient_solver.hpp) as a run steps it (run/stepper.hpp): its solver, the per-cell
/// outputs of a step, the stability scan, the snapshot fields, and each of them on MPI ranks
/// (kColourGradientHalo layers, even cuts, the combined scan).
#pragma once

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "lbm/io/vti_writer.hpp"
#include "lbm/parallel/checkpoint.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/parallel/distributed.hpp"
#include "lbm/scene/scene.hpp"
#include "lbm/solver/colour_gradient_solver.hpp"

namespace lbm::run {

/// What the stability check finds over the fluid cells.
struct ColourScan {
  bool finite = true;
  index_t bad = -1, fastest = -1;
  double mach = 0;  ///< largest |u| / c_k, with c_k the sound speed of the cell's main colour
  /// Largest |p / p_0 - 1| with p = sum_k rho_k c_k^2 and p_0 = 1/3, the fluid's at rest density
  /// (the pressure carries the density of both phases: a sound run stays within its hydrostatic
  /// compression plus Ma^2), and its cell.
  double excursion = 0;
  index_t excursion_at = -1;
};

/// The per-cell fields a step may write (ColourOutputs), over a box.
template <Real T>
struct ColourFields {
  std::vector<T> shear, pressure, nu;
  explicit ColourFields(std::size_t n = 0) : shear(n, T(0)), pressure(n, T(0)), nu(n, T(0)) {}
  ColourOutputs<T> outputs() { return {shear.data(), pressure.data(), nu.data()}; }
  std::size_t bytes() const { return 3 * shear.size() * sizeof(T); }
};

/// The stability scan of the fluid cells (x, y, z) for which counted(x, y, z), in index order: the
/// first non-finite cell, and the first cell of the largest Mach number and pressure excursion.
template <Real T, class Counted>
ColourScan colour_scan(const ColourGradientSolver<T>& s, Counted counted) {
  const Grid& g = s.grid();
  ColourScan r;
  const colour::DensityRatio& d = s.density();
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        const index_t n = g.index(x, y, z);
        if (s.flags().is_wall(n) || !counted(x, y, z)) continue;
        const ColourCell c = s.cell(x, y, z);
        const double u2 = c.ux * c.ux + c.uy * c.uy + c.uz * c.uz;
        if (!std::isfinite(c.rho_r) || !std::isfinite(c.rho_b) || !std::isfinite(u2)) {
          if (r.finite) r.finite = false, r.bad = n;
          continue;
        }
        const double e = std::abs(3 * d.pressure(c.rho_r, c.rho_b) - 1);
        if (e > r.excursion) r.excursion = e, r.excursion_at = n;
        const double cs2 = d.phi(c.rho_r, c.rho_b) > 0 ? d.cs2_r : d.cs2_b;
        const double mach = std::sqrt(u2 / cs2);
        if (mach > r.mach) r.mach = mach, r.fastest = n;
      }
  return r;
}

/// The documented output arrays of the cells [lo, lo + n) of `s` (local coordinates), x fastest:
/// fill is the grain share; pressure, inertial number and shear rate are the grains', 0 in the
/// fluid; and the order parameter and density. The rheology fields are of the output step (zero
/// in a snapshot made by the stability check between outputs).
template <Real T>
std::vector<io::CellArray> colour_snapshot_arrays(const ColourGradientSolver<T>& s, const ColourFields<T>& f,
                                                  const Scene& sc, std::array<int, 3> lo, std::array<int, 3> n) {
  const UnitConverter& u = sc.disc.units;
  const Grid& g = s.grid();
  const std::size_t cells = std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]);
  io::CellArray fill{"fill", 1, {}}, phase{"order_parameter", 1, {}}, vel{"velocity", 3, {}}, rho{"density", 1, {}},
      p{"pressure", 1, {}}, inr{"inertial_number", 1, {}}, nu{"viscosity", 1, {}}, gd{"shear_rate", 1, {}},
      flags{"flags", 1, {}};
  for (auto* a : {&fill, &phase, &rho, &p, &inr, &nu, &gd, &flags}) a->values.reserve(cells);
  vel.values.reserve(3 * cells);
  const MuI mi = sc.colour().setup.grains ? sc.colour().setup.grains->mu_i : sc.mu_i_params();
  for (int z = lo[2]; z < lo[2] + n[2]; ++z)
    for (int y = lo[1]; y < lo[1] + n[1]; ++y)
      for (int x = lo[0]; x < lo[0] + n[0]; ++x) {
        const index_t c = g.index(x, y, z);
        const std::size_t k = std::size_t(c);
        const bool wall = s.flags().is_wall(c);
        const ColourCell cc = wall ? ColourCell{0, 0, 0, 0, 0} : s.cell(x, y, z);
        const double ph = wall ? -1 : s.density().phi(cc.rho_r, cc.rho_b);
        fill.values.push_back(float(0.5 * (1 + ph)));
        phase.values.push_back(float(ph));
        rho.values.push_back(float((cc.rho_r + cc.rho_b) * u.rho0));
        vel.values.insert(vel.values.end(), {float(u.velocity_to_si(cc.ux)), float(u.velocity_to_si(cc.uy)),
                                             float(u.velocity_to_si(cc.uz))});
        const double P = wall ? 0 : double(f.pressure[k]), rate = wall ? 0 : double(f.shear[k]);
        p.values.push_back(float(u.pressure_to_si(P)));
        gd.values.push_back(float(u.shear_rate_to_si(rate)));
        nu.values.push_back(float(wall ? 0.0 : u.viscosity_to_si(double(f.nu[k]))));
        const double I = sc.mu_i() && P > 0 ? mi.d * rate / std::sqrt(P / mi.rho_p) : 0.0;
        inr.values.push_back(float(I));
        flags.values.push_back(float(s.flags()[c]));
      }
  std::vector<io::CellArray> arrays;
  for (io::CellArray* a : {&fill, &phase, &vel, &rho, &p, &inr, &nu, &gd, &flags}) arrays.push_back(std::move(*a));
  return arrays;
}

template <Real T>
struct ColourGradientModel {
  using Solver = ColourGradientSolver<T>;
  using Fields = ColourFields<T>;
  using Scan = ColourScan;
  using Mass = std::array<double, 2>;  ///< the grains', the fluid's
  struct Counts {};                    ///< the grain clips are the solver's own (gathered at a sync)
  static constexpr int kHalo = parallel::kColourGradientHalo;

  const Scene& sc;

  using RankSolver = Solver;  ///< the ranks' blocks step the same solver
  struct StageTimes {};       ///< not timed by stage
  static const StageTimes& stage_times(const Solver&) {
    static const StageTimes none;
    return none;
  }

  Solver solver() const { return Solver(sc.colour().setup); }
  /// This rank's block: the split of y and z with the smallest cut, even cuts (every fluid cell
  /// of this model costs the same).
  parallel::Distributed<Solver> distributed(const parallel::Communicator& c) const {
    const parallel::Block b = parallel::make_block(
        sc.colour().setup.grid, parallel::choose_dims(sc.colour().setup.grid, c.size(), kHalo), c.rank(), kHalo);
    return parallel::Distributed<Solver>(sc.colour().setup, b, c);
  }
  /// A flat bed of grains below fill_level, the fluid above, in hydrostatic balance (scene.hpp).
  auto initial() const { return colour_gradient_initial(sc); }

  template <class X>
  static void step(X& x, Solver& s, double speed, bool outputs, Fields& f, Counts&) {
    s.set_wall_speed(speed);
    if (outputs) s.set_outputs(f.outputs());
    x.step();
    if (outputs) s.set_outputs({});
  }

  static Scan scan(const Solver& s, Mass& masses) {
    masses = s.masses();
    return colour_scan(s, [](int, int, int) { return true; });
  }

  /// Each rank scans its owned cells, and the root combines the scans as the serial scan of the
  /// whole box finds them (the cells as global indices; ties go to the first cell in index order,
  /// as the serial scan's strict comparisons do). `masses`: each colour's, exact over the ranks
  /// (the serial masses to the bit). Returns the combined scan on the root, the rank's own elsewhere.
  static Scan rank_check(parallel::Distributed<Solver>& d, Mass& masses) {
    const auto& comm = d.comm();
    const parallel::Block& b = d.block();
    ColourScan r = colour_scan(d.solver(), [&](int x, int y, int z) { return b.owns(x, y, z); });
    r.bad = b.global_index(r.bad), r.fastest = b.global_index(r.fastest),
    r.excursion_at = b.global_index(r.excursion_at);
    masses = d.masses();
    const std::vector<char> all = comm.gather(&r, sizeof r);
    if (!comm.root()) return r;
    auto better = [](double v, index_t at, double best, index_t best_at) {
      return at >= 0 && (best_at < 0 || v > best || (v == best && at < best_at));
    };
    ColourScan t;
    for (int k = 0; k < comm.size(); ++k) {
      ColourScan q;
      std::memcpy(&q, all.data() + std::size_t(k) * sizeof q, sizeof q);
      if (!q.finite && (t.finite || q.bad < t.bad)) t.finite = false, t.bad = q.bad;
      if (better(q.mach, q.fastest, t.mach, t.fastest)) t.mach = q.mach, t.fastest = q.fastest;
      if (better(q.excursion, q.excursion_at, t.excursion, t.excursion_at))
        t.excursion = q.excursion, t.excursion_at = q.excursion_at;
    }
    return t;
  }

  /// The state, the velocity of the last collision, the output fields and the grain clips
  /// (summed) into the root's `whole` and `wf` (null elsewhere).
  static void rank_sync(parallel::Distributed<Solver>& d, Solver* whole, const Fields& f, Fields* wf, Counts&,
                        Counts*) {
    const auto& comm = d.comm();
    parallel::gather_state(d, whole);
    std::vector<std::vector<T>> v;
    d.solver().visit_velocity(
        [&](const char*, T* p, std::size_t) { v.push_back(parallel::gather_owned(d.block(), comm, p)); });
    auto gs = parallel::gather_owned(d.block(), comm, f.shear.data());
    auto gp = parallel::gather_owned(d.block(), comm, f.pressure.data());
    auto gn = parallel::gather_owned(d.block(), comm, f.nu.data());
    const GrainClips& c = d.solver().grain_clips();
    const GrainClips sum{long(comm.sum(std::int64_t(c.at_min))), long(comm.sum(std::int64_t(c.at_max))),
                         long(comm.sum(std::int64_t(c.unyielded)))};
    if (!whole) return;
    std::size_t k = 0;
    whole->visit_velocity([&](const char*, T* p, std::size_t) { std::copy(v[k].begin(), v[k].end(), p), ++k; });
    wf->shear = std::move(gs), wf->pressure = std::move(gp), wf->nu = std::move(gn);
    whole->set_grain_clips(sum);
  }
  static void gathered(Solver&, long) {}

  std::vector<io::CellArray> snapshot_arrays(const Solver& s, const Fields& f, std::array<int, 3> lo,
                                             std::array<int, 3> n) const {
    return colour_snapshot_arrays(s, f, sc, lo, n);
  }
  bool snapshot_pieces() const { return true; }
};

}  // namespace lbm::run
