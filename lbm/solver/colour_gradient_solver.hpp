/// \brief Two immiscible fluids R and B resolved on one D3Q19 lattice: the colour-gradient model
/// (Gunstensen et al., PRA 43 (1991) 4320; recolouring of Latva-Kokko & Rothman, PRE 71 (2005)
/// 056702; the continuum-surface-force tension of Liu, Valocchi & Kang, PRE 85 (2012) 046309).
///
/// Each fluid cell holds two population sets, R_i and B_i; the total f_i = R_i + B_i is collided
/// as one fluid. One time step, in order:
///   1. densities rho_R, rho_B and the order parameter phi (colour_gradient/phase_field.hpp);
///      wall cells take the weighted mean phi and densities of their fluid neighbours (a neutral
///      wall, a 90 degree contact angle); with grains, the level of the liquid's pressure
///   2. grad phi (isotropic stencil) and the interface normal n; with a density ratio, grad rho_k
///   3. per cell: kappa = -div n and the force density F = body force + (sigma / 2) kappa grad phi
///      (colour_gradient/surface_tension.hpp); TRT + Guo collision of f with nu from the harmonic
///      interpolation of the dynamic viscosities (the grains' from mu(I), GrainRheology), each
///      colour's rest fraction and, with a density ratio, the stress correction; recolouring into
///      R_i, B_i (colour_gradient/recolouring.hpp)
///   4. both sets streamed (two lattices, pull); at every wall link the half-way bounce-back with
///      each colour's moving-wall term; the net mass of each colour the walls added is taken back
///      from that colour's cells in proportion to their share
/// This is the readable reference form of the model: scalar, one OpenMP loop per sweep. Each
/// colour's mass is kept to round-off.
///
/// Density ratio (colour_gradient/density_ratio.hpp): fluid k of rest density rho_k0 has its own
/// rest fraction alpha_k in the equilibrium, so its sound speed c_k^2 = (1 - alpha_k) / 2 makes
/// the pressure rho_k0 c_k^2 the same on both sides of a flat interface (Grunau, Chen & Eggert,
/// Phys. Fluids A 5 (1993) 2557; Leclaire et al., PRE 85 (2012) 066701 for D3Q19). The error this
/// leaves in the viscous stress where the density changes, nu (u grad rho + (u grad rho)^T) and a
/// bulk term, is removed by a second-order source in the collision (Huang, Huang & Lu, Comput.
/// Fluids 93 (2014) 164; Ba et al., PRE 94 (2016) 023310).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <type_traits>
#include <vector>

#include "lbm/boundary/link_list.hpp"
#include "lbm/collision/collision_models.hpp"
#include "lbm/colour_gradient/density_ratio.hpp"
#include "lbm/colour_gradient/phase_field.hpp"
#include "lbm/colour_gradient/recolouring.hpp"
#include "lbm/colour_gradient/surface_tension.hpp"
#include "lbm/core/aligned_buffer.hpp"
#include "lbm/core/error.hpp"
#include "lbm/core/exact_sum.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/flag_field.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/field/row_neighbours.hpp"
#include "lbm/geometry/sdf.hpp"
#include "lbm/lattice/d3q19.hpp"
#include "lbm/rheology/bounds.hpp"
#include "lbm/rheology/mu_i.hpp"
#include "lbm/rheology/relaxation.hpp"
#include "lbm/solver/colour_gradient_setup.hpp"

namespace lbm {

/// Cells of the grain phase clipped at the bounds of GrainRheology in the last step.
struct GrainClips {
  long at_min = 0, at_max = 0, unyielded = 0;
};

/// Per-cell fields a step may also write (lattice units; null: not written), for the snapshots:
/// the grains' strain rate gammadot = Q / (2 rho c_s^2 tau) and granular pressure P (grain
/// cells only, 0 elsewhere), and every cell's kinematic viscosity after the interpolation.
template <Real T>
struct ColourOutputs {
  T* shear_rate = nullptr;
  T* pressure = nullptr;
  T* viscosity = nullptr;
};

template <Real T>
class ColourGradientSolver {
 public:
  using L = D3Q19;

  explicit ColourGradientSolver(const ColourGradientSetup& s)
      : setup_(s),
        density_(colour::DensityRatio::of(s.rho_r, s.rho_b)),
        flags_(s.grid),
        r_(s.grid),
        b_(s.grid),
        r_next_(s.grid),
        b_next_(s.grid) {
    if (!(s.nu_r > 0) || !(s.nu_b > 0)) throw Error("colour gradient: the viscosities must be positive");
    if (!(s.beta > 0) || s.beta > 1) throw Error("colour gradient: beta must be in (0, 1]");
    flag_walls(s.walls, flags_, s.placement);
    links_ = build_links(s.walls, flags_, WallScheme::kHalfWay, s.placement);
    wall_added_.assign(2 * links_.cells.size(), 0.0);
    const std::size_t n = std::size_t(s.grid.size());
    phi_ = AlignedBuffer<T>(n, T(0));
    rho_r_ = AlignedBuffer<T>(n, T(0));
    rho_b_ = AlignedBuffer<T>(n, T(0));
    if constexpr (kCarry) carry_r_ = AlignedBuffer<T>(n, T(0)), carry_b_ = AlignedBuffer<T>(n, T(0));
    if (s.grains) {
      if (!(s.grains->bounds.tau_min > 0.5) || !(s.grains->bounds.tau_max > s.grains->bounds.tau_min))
        throw Error("colour gradient: the grains' tau bounds must satisfy 1/2 < tau_min < tau_max");
      clip_.assign(n, 0);
    }
    for (auto& v : grad_rho_) v = AlignedBuffer<T>(density_.matched() ? 0 : n, T(0));
    for (auto& v : grad_) v = AlignedBuffer<T>(n, T(0));
    for (auto& v : normal_) v = AlignedBuffer<T>(n, T(0));
    for (auto& v : velocity_) v = AlignedBuffer<T>(n, T(0));
    // The wall cells next to the fluid: their phi is set each step for the gradient stencil.
    const Grid& g = s.grid;
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y)
        for (int x = 0; x < g.nx; ++x) {
          const index_t c = g.index(x, y, z);
          if (!flags_.is_wall(c)) continue;
          for (int i = 1; i < L::Q; ++i)
            if (!flags_.is_wall(g.neighbour(x, y, z, L::c[i][0], L::c[i][1], L::c[i][2]))) {
              wet_walls_.push_back(c);
              break;
            }
        }
  }

  const Grid& grid() const { return setup_.grid; }
  const FlagField& flags() const { return flags_; }
  /// The halo exchange on MPI ranks (parallel/halo_exchange.hpp) sends both colours' populations
  /// and float's carried roundings only for the fluid cells: a wall cell's are never written.
  static bool halo_sparse(const char* name) {
    return std::strncmp(name, "red_", 4) == 0 || std::strncmp(name, "blue_", 5) == 0 ||
           std::strncmp(name, "carry_", 6) == 0;
  }
  bool halo_cell(index_t n) const { return !flags_.is_wall(n); }
  const colour::DensityRatio& density() const { return density_; }

  /// Sets every fluid cell to the equilibrium of fn(x, y, z) = ColourCell.
  template <class Fn>
  void initialise(Fn fn) {
    const Grid& g = grid();
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y)
        for (int x = 0; x < g.nx; ++x) {
          const index_t n = g.index(x, y, z);
          const ColourCell c = flags_.is_wall(n) ? ColourCell{0, 0, 0, 0, 0} : fn(x, y, z);
          const double rho = c.rho_r + c.rho_b, usq = c.ux * c.ux + c.uy * c.uy + c.uz * c.uz;
          // Each colour's own rest fraction: phi_0 = 1 - 2 c_k^2, phi_i = 3 w_i c_k^2.
          for (int i = 0; i < L::Q; ++i) {
            const double cu = L::c[i][0] * c.ux + L::c[i][1] * c.uy + L::c[i][2] * c.uz;
            const double moving = L::w[i] * (3 * cu + 4.5 * cu * cu - 1.5 * usq);
            const double rest_r = i == 0 ? 1 - 2 * density_.cs2_r : 3 * L::w[i] * density_.cs2_r;
            const double rest_b = i == 0 ? 1 - 2 * density_.cs2_b : 3 * L::w[i] * density_.cs2_b;
            r_(n, i) = T(c.rho_r * (rest_r + moving)), b_(n, i) = T(c.rho_b * (rest_b + moving));
          }
          phi_[std::size_t(n)] = T(density_.phi(c.rho_r, c.rho_b));
          rho_r_[std::size_t(n)] = T(c.rho_r), rho_b_[std::size_t(n)] = T(c.rho_b);
          if (rho > 0)
            velocity_[0][std::size_t(n)] = T(c.ux), velocity_[1][std::size_t(n)] = T(c.uy),
            velocity_[2][std::size_t(n)] = T(c.uz);
        }
  }

  void step() {
    densities();
    if (setup_.grains) liquid_level();
    gradients();
    collide_and_recolour();
    if (setup_.grains) count_grain_clips();
    stream();
  }

  void run(long steps) {
    for (long k = 0; k < steps; ++k) step();
  }

  /// The walls' speed as a fraction of the set-up's (a spin-up ramp).
  void set_wall_speed(double s) { wall_speed_ = s; }
  /// The fields the next steps also write (ColourOutputs); a default ColourOutputs stops them.
  void set_outputs(const ColourOutputs<T>& o) { outputs_ = o; }

  /// Every array the future of the run depends on, by name: v(name, pointer, count) for each
  /// colour's populations (one array per direction), float's carried roundings and the liquid's
  /// pressure level (one value). The other fields are recomputed from these at the start of a
  /// step, so a state saved and loaded through this visitor continues bit for bit.
  template <class Visitor>
  void visit_state(Visitor&& v) {
    const std::size_t n = std::size_t(grid().size());
    static const char* names[2][L::Q] = {
        {"red_00", "red_01", "red_02", "red_03", "red_04", "red_05", "red_06", "red_07", "red_08", "red_09", "red_10",
         "red_11", "red_12", "red_13", "red_14", "red_15", "red_16", "red_17", "red_18"},
        {"blue_00", "blue_01", "blue_02", "blue_03", "blue_04", "blue_05", "blue_06", "blue_07", "blue_08", "blue_09",
         "blue_10", "blue_11", "blue_12", "blue_13", "blue_14", "blue_15", "blue_16", "blue_17", "blue_18"}};
    for (int i = 0; i < L::Q; ++i) v(names[0][i], r_.dir(i), n), v(names[1][i], b_.dir(i), n);
    if constexpr (kCarry) v("carry_red", carry_r_.data(), n), v("carry_blue", carry_b_.data(), n);
    v("liquid_level", &liquid_level_, std::size_t(1));
  }

  /// The fields of the last collision that cell() and max_speed() read besides the state, by
  /// name: the velocity's components (a run on ranks gathers them into the root's whole-box
  /// solver with the state, run/colour_gradient_run.cpp).
  template <class Visitor>
  void visit_velocity(Visitor&& v) {
    const std::size_t n = std::size_t(grid().size());
    v("velocity_x", velocity_[0].data(), n), v("velocity_y", velocity_[1].data(), n),
        v("velocity_z", velocity_[2].data(), n);
  }

  ColourCell cell(int x, int y, int z) const {
    const index_t n = grid().index(x, y, z);
    double rr = 0, rb = 0;
    for (int i = 0; i < L::Q; ++i) rr += r_(n, i), rb += b_(n, i);
    const std::size_t k = std::size_t(n);
    return {rr, rb, double(velocity_[0][k]), double(velocity_[1][k]), double(velocity_[2][k])};
  }
  /// The order parameter of the last step (recomputed at the start of the next).
  double phi(int x, int y, int z) const { return phi_[std::size_t(grid().index(x, y, z))]; }
  /// The pressure sum_k rho_k c_k^2 of the current populations.
  double pressure(int x, int y, int z) const {
    const ColourCell c = cell(x, y, z);
    return density_.pressure(c.rho_r, c.rho_b);
  }

  /// The grain cells (phi > 0) at the tau bounds in the last step.
  const GrainClips& grain_clips() const { return grain_clips_; }

  /// Total mass of each colour over the fluid cells.
  std::array<double, 2> masses() const {
    const auto m = owned_masses();
    return {m[0].value(), m[1].value()};
  }
  /// The mass of each colour over the owned fluid cells (every cell of a whole box), each row in
  /// order and the rows summed exactly: the ranks' sums add up to the serial masses.
  std::array<ExactSum, 2> owned_masses() const {
    std::array<ExactSum, 2> m;
    for_each_owned_row([&](int y, int z) {
      double mr = 0, mb = 0;
      for (int x = 0; x < grid().nx; ++x) {
        const index_t n = grid().index(x, y, z);
        if (flags_.is_wall(n)) continue;
        for (int i = 0; i < L::Q; ++i) mr += r_(n, i), mb += b_(n, i);
        if constexpr (kCarry) mr += double(carry_r_[std::size_t(n)]), mb += double(carry_b_[std::size_t(n)]);
      }
      m[0].add(mr), m[1].add(mb);
    });
    return m;
  }

  /// On a rank's box: called in each step with the sums of the liquid's pressure level and of the
  /// walls' net mass of each colour over the owned cells; it must make them the sums over every
  /// rank (parallel/distributed.hpp).
  void set_global_sum(GlobalSum f) { global_sum_ = std::move(f); }
  /// After the halo was overwritten (parallel/): nothing of this model is derived from it.
  void halo_loaded() {}
  /// Nothing of this model's state is scratch (the name the parallel tests call on every solver).
  void clear_scratch() {}
  /// After a checkpoint's state was loaded (parallel/checkpoint.hpp): nothing is derived from it.
  void state_loaded(long) {}
  /// Sets the grain clip counts (a run on ranks: their sums over the ranks, run/colour_gradient_run.cpp).
  void set_grain_clips(const GrainClips& c) { grain_clips_ = c; }

  /// Largest |u| of the last collision over the fluid cells.
  double max_speed() const {
    double m = 0;
    for (index_t n = 0; n < grid().size(); ++n) {
      if (flags_.is_wall(n)) continue;
      const std::size_t k = std::size_t(n);
      m = std::max(m, std::sqrt(double(velocity_[0][k]) * velocity_[0][k] + double(velocity_[1][k]) * velocity_[1][k] +
                                double(velocity_[2][k]) * velocity_[2][k]));
    }
    return m;
  }

  std::size_t field_bytes() const {
    std::size_t extra = carry_r_.bytes() + carry_b_.bytes();
    for (const auto& v : grad_rho_) extra += v.bytes();
    return 4 * r_.bytes() + flags_.bytes() + 12 * phi_.bytes() + extra;
  }

 private:
  /// fn(y, z) for every owned row (x is never cut, parallel/decomposition.hpp), in order.
  template <class Fn>
  void for_each_owned_row(Fn fn) const {
    const Grid& g = grid();
    const BoxPlacement& box = setup_.placement;
    for (int z = box.halo[2]; z < g.nz - box.halo[2]; ++z)
      for (int y = box.halo[1]; y < g.ny - box.halo[1]; ++y) fn(y, z);
  }

  /// fn(x, y, z, n, row) for every fluid cell, rows split across the threads.
  template <class Fn>
  void for_each_fluid_cell(Fn fn) const {
    const Grid& g = grid();
#pragma omp parallel for collapse(2) schedule(static) if (g.size() > 4096)
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y) {
        const RowNeighbours row(g, y, z);
        for (int x = 0; x < g.nx; ++x) {
          const index_t n = g.index(x, y, z);
          if (!flags_.is_wall(n)) fn(x, n, row);
        }
      }
  }

  void densities() {
    const Grid& g = grid();
    for_each_fluid_cell([&](int, index_t n, const RowNeighbours&) {
      T rr = 0, rb = 0;
      for (int i = 0; i < L::Q; ++i) rr += r_(n, i), rb += b_(n, i);
      const std::size_t k = std::size_t(n);
      phi_[k] = density_.phi(rr, rb), rho_r_[k] = rr, rho_b_[k] = rb;
    });
    // A neutral wall: the weighted mean of the fluid neighbours' phi (and densities, for their
    // gradients: no flux of either through the wall).
#pragma omp parallel for schedule(static) if (g.size() > 4096)
    for (std::size_t k = 0; k < wet_walls_.size(); ++k) {
      const index_t n = wet_walls_[k];
      const auto [x, y, z] = g.coords(n);
      T sum = 0, sum_r = 0, sum_b = 0, wsum = 0;
      for (int i = 1; i < L::Q; ++i) {
        const index_t nb = g.neighbour(x, y, z, L::c[i][0], L::c[i][1], L::c[i][2]);
        if (flags_.is_wall(nb)) continue;
        const std::size_t m = std::size_t(nb);
        sum += T(L::w[i]) * phi_[m], sum_r += T(L::w[i]) * rho_r_[m], sum_b += T(L::w[i]) * rho_b_[m];
        wsum += T(L::w[i]);
      }
      const std::size_t m = std::size_t(n);
      phi_[m] = sum / wsum, rho_r_[m] = sum_r / wsum, rho_b_[m] = sum_b / wsum;
    }
  }

  /// g.(x - x_c) at cell (x, y, z): the hydrostatic pressure of a fluid of density rho below x_c
  /// is rho times this. At global coordinates, so a rank's box sees the serial potential.
  double potential(int x, int y, int z) const {
    const Vec3& c = setup_.grains->centre;
    const Vec3 p = setup_.placement.global(x, y, z);
    const auto& g = setup_.gravity;
    return g[0] * (p.x() - c.x()) + g[1] * (p.y() - c.y()) + g[2] * (p.z() - c.z());
  }

  /// The mean over the owned cells of pure B (phi < -0.99) of p - rho_B0 g.(x - x_c), an exact
  /// sum (the result depends neither on the number of threads nor on the split over ranks);
  /// unchanged when there is no such cell.
  void liquid_level() {
    const Grid& g = grid();
    ExactSum sum;
    std::int64_t count = 0;
    for_each_owned_row([&](int y, int z) {
      double row = 0;
      for (int x = 0; x < g.nx; ++x) {
        const std::size_t k = std::size_t(g.index(x, y, z));
        if (flags_.is_wall(index_t(k)) || !(phi_[k] < T(-0.99))) continue;
        row += density_.pressure(double(rho_r_[k]), double(rho_b_[k])) - density_.rho_b0 * potential(x, y, z);
        ++count;
      }
      sum.add(row);
    });
    if (global_sum_) global_sum_({&sum, 1}, {&count, 1});
    if (count > 0) liquid_level_ = sum.value() / double(count);
  }

  void gradients() {
    for_each_fluid_cell([&](int x, index_t n, const RowNeighbours& row) {
      index_t nb[L::Q];
      row.of(x, nb);
      const std::array<T, 3> d = colour::isotropic_gradient<T>(nb, [&](index_t m) { return phi_[std::size_t(m)]; });
      const std::array<T, 3> nn = colour::interface_normal(d);
      for (int a = 0; a < 3; ++a) grad_[a][std::size_t(n)] = d[a], normal_[a][std::size_t(n)] = nn[a];
      if (!density_.matched()) {
        const auto gr = colour::isotropic_gradient<T>(nb, [&](index_t m) { return rho_r_[std::size_t(m)]; });
        const auto gb = colour::isotropic_gradient<T>(nb, [&](index_t m) { return rho_b_[std::size_t(m)]; });
        for (int a = 0; a < 3; ++a) grad_rho_[a][std::size_t(n)] = gr[a], grad_rho_[3 + a][std::size_t(n)] = gb[a];
      }
    });
  }

  void collide_and_recolour() {
    const T sigma = T(setup_.sigma), beta = T(setup_.beta), nu_r = T(setup_.nu_r), nu_b = T(setup_.nu_b);
    const TRT trt{setup_.magic};
    const bool matched = density_.matched();
    const bool grains = setup_.grains.has_value();
    for_each_fluid_cell([&](int x, index_t n, const RowNeighbours& row) {
      const std::size_t k = std::size_t(n);
      // The colour masses are summed in double (see the end of the cell).
      T f[L::Q], jx = 0, jy = 0, jz = 0;
      double mass_r = 0, mass_b = 0;
      for (int i = 0; i < L::Q; ++i) {
        const T ri = r_(n, i), bi = b_(n, i);
        f[i] = ri + bi, mass_r += ri, mass_b += bi;
        jx += T(L::c[i][0]) * f[i], jy += T(L::c[i][1]) * f[i], jz += T(L::c[i][2]) * f[i];
      }
      if constexpr (kCarry) mass_r += double(carry_r_[k]), mass_b += double(carry_b_[k]);
      const T rr = T(mass_r), rb = T(mass_b);
      const T rho = rr + rb;
      const std::array<T, 3> grad{grad_[0][k], grad_[1][k], grad_[2][k]};
      std::array<T, 3> force{T(setup_.force_density[0]) + rho * T(setup_.gravity[0]),
                             T(setup_.force_density[1]) + rho * T(setup_.gravity[1]),
                             T(setup_.force_density[2]) + rho * T(setup_.gravity[2])};
      index_t nb[L::Q];
      if (sigma != T(0) || !matched) row.of(x, nb);
      if (sigma != T(0)) {
        const T div_n = colour::isotropic_divergence<T>(nb, [&](index_t m) {
          const std::size_t j = std::size_t(m);
          return std::array<T, 3>{normal_[0][j], normal_[1][j], normal_[2][j]};
        });
        const std::array<T, 3> fs = colour::surface_force(sigma, grad, div_n);
        for (int a = 0; a < 3; ++a) force[a] += fs[a];
      }
      const T ux = (jx + T(0.5) * force[0]) / rho, uy = (jy + T(0.5) * force[1]) / rho,
              uz = (jz + T(0.5) * force[2]) / rho;
      velocity_[0][k] = ux, velocity_[1][k] = uy, velocity_[2][k] = uz;
      T nu_grains = nu_r;
      if (grains) nu_grains = grain_viscosity(f, rho, rr, rb, {ux, uy, uz}, force, n);
      const T nu = density_.viscosity(density_.phi(rr, rb), nu_grains, nu_b);
      if (outputs_.viscosity) outputs_.viscosity[k] = nu;
      const T tau = T(3) * nu + T(0.5);
      const T wp = T(1) / tau, wm = trt.omega_minus(wp);
      const T usq = ux * ux + uy * uy + uz * uz, uf = ux * force[0] + uy * force[1] + uz * force[2];
      // The velocity-free part of the moving equilibria is 3 p w_i (rho w_i when p = rho / 3).
      const T p3 = matched ? rho : T(3) * density_.pressure(rr, rb);
      std::array<T, 6> corr{T(0), T(0), T(0), T(0), T(0), T(0)};
      if (!matched) {
        // grad rho_R and grad rho_B made consistent with the links (density_ratio.hpp); a wall
        // neighbour counts as a continuation of this cell.
        std::array<T, 3> gr, gb;
        for (int a = 0; a < 3; ++a) {
          const index_t up = nb[2 * a + 1], down = nb[2 * a + 2];
          const bool wall_up = flags_.is_wall(up), wall_down = flags_.is_wall(down);
          const auto& g_r = grad_rho_[a];
          const auto& g_b = grad_rho_[3 + a];
          gr[a] = colour::link_consistent(g_r[k], wall_up ? g_r[k] : g_r[std::size_t(up)],
                                          wall_down ? g_r[k] : g_r[std::size_t(down)]);
          gb[a] = colour::link_consistent(g_b[k], wall_up ? g_b[k] : g_b[std::size_t(up)],
                                          wall_down ? g_b[k] : g_b[std::size_t(down)]);
        }
        corr = colour::stress_correction<T>(density_, {ux, uy, uz}, gr, gb);
        for (T& v : corr) v *= T(1) - T(0.5) * wp;
      }
      // Rest direction.
      {
        const T w = T(L::w[0]);
        const T feq = rho - T(2) / T(3) * p3 - w * rho * T(1.5) * usq;
        f[0] += -wp * (f[0] - feq) + (T(1) - T(0.5) * wp) * w * T(-3) * uf;
        if (!matched) f[0] += colour::second_moment_source(0, corr);
      }
      // Pairs (i, i + 1), i odd: the even and odd parts relax apart (TRT), with Guo's source.
      for (int i = 1; i < L::Q; i += 2) {
        const T w = T(L::w[i]);
        const T cu = T(L::c[i][0]) * ux + T(L::c[i][1]) * uy + T(L::c[i][2]) * uz;
        const T cf = T(L::c[i][0]) * force[0] + T(L::c[i][1]) * force[1] + T(L::c[i][2]) * force[2];
        const T eq_even = w * (p3 + rho * (T(4.5) * cu * cu - T(1.5) * usq)), eq_odd = T(3) * w * rho * cu;
        const T even = T(0.5) * (f[i] + f[i + 1]), odd = T(0.5) * (f[i] - f[i + 1]);
        T src_even = (T(1) - T(0.5) * wp) * w * (T(-3) * uf + T(9) * cu * cf);
        if (!matched) src_even += colour::second_moment_source(i, corr);
        const T src_odd = (T(1) - T(0.5) * wm) * T(3) * w * cf;
        const T de = -wp * (even - eq_even) + src_even, dodd = -wm * (odd - eq_odd) + src_odd;
        f[i] += de + dodd, f[i + 1] += de - dodd;
      }
      T rc[L::Q], bc[L::Q];
      colour::recolour(f, rr, rb, grad, beta, p3 / rho, rc, bc);
      // Each colour's mass is kept to one rounding of the rest population, not only to the
      // round-off of the collision and the recolouring (a bias that reached 2e-5 in float over
      // 1500 steps): the rest populations take what the moving ones do not hold. In float, that
      // one rounding is kept too (carry_r_, carry_b_) and given back at the next step: near a
      // steady state a cell rounds the same way every step, so the roundings add up instead of
      // averaging out (1e-5 over the channel's 500 000 steps).
      double moving_r = 0, moving_b = 0;
      for (int i = 1; i < L::Q; ++i) moving_r += rc[i], moving_b += bc[i];
      rc[0] = T(mass_r - moving_r), bc[0] = T(mass_b - moving_b);
      if constexpr (kCarry) {
        carry_r_[k] = T((mass_r - moving_r) - double(rc[0]));
        carry_b_[k] = T((mass_b - moving_b) - double(bc[0]));
      }
      for (int i = 0; i < L::Q; ++i) r_(n, i) = rc[i], b_(n, i) = bc[i];
    });
  }

  /// The grains' kinematic viscosity in a cell from mu(I) (GrainRheology), with the force-corrected
  /// non-equilibrium stress of the pre-collision populations f (as collision/cell_collision.hpp
  /// measures it); records the clip of the cell in clip_.
  T grain_viscosity(const T* f, T rho, T rr, T rb, const std::array<T, 3>& u, const std::array<T, 3>& F,
                    index_t n) const {
    const GrainRheology& gr = *setup_.grains;
    T p[6] = {0, 0, 0, 0, 0, 0};  // xx yy zz xy xz yz
    for (int i = 1; i < L::Q; ++i) {
      const T cx = T(L::c[i][0]), cy = T(L::c[i][1]), cz = T(L::c[i][2]);
      p[0] += cx * cx * f[i], p[1] += cy * cy * f[i], p[2] += cz * cz * f[i];
      p[3] += cx * cy * f[i], p[4] += cx * cz * f[i], p[5] += cy * cz * f[i];
    }
    // Pi^neq = Pi - p I - rho u u + (F u + u F) / 2; p I drops out of the deviator.
    p[0] += -rho * u[0] * u[0] + F[0] * u[0];
    p[1] += -rho * u[1] * u[1] + F[1] * u[1];
    p[2] += -rho * u[2] * u[2] + F[2] * u[2];
    p[3] += -rho * u[0] * u[1] + T(0.5) * (F[0] * u[1] + u[0] * F[1]);
    p[4] += -rho * u[0] * u[2] + T(0.5) * (F[0] * u[2] + u[0] * F[2]);
    p[5] += -rho * u[1] * u[2] + T(0.5) * (F[1] * u[2] + u[1] * F[2]);
    const T Q = deviator_norm(p[0], p[1], p[2], p[3], p[4], p[5]);
    const auto [x, y, z] = grid().coords(n);
    const T P = T(double(density_.pressure(rr, rb)) - (liquid_level_ + density_.rho_b0 * potential(x, y, z)));
    const CellStress<T> cell{Q, rho, std::max(P, T(gr.bounds.p_min))};
    int clip = 0;
    const T tau = clip_tau(gr.mu_i.tau(n, cell, T(0)), T(gr.bounds.tau_min), T(gr.bounds.tau_max), clip);
    // Only a cell mostly of grains counts as clipped.
    const bool grain_cell = density_.phi(rr, rb) > T(0);
    clip_[std::size_t(n)] = grain_cell ? std::uint8_t(clip) : std::uint8_t(0);
    if (outputs_.shear_rate) outputs_.shear_rate[n] = grain_cell ? shear_rate_from_stress(Q, rho, tau) : T(0);
    if (outputs_.pressure) outputs_.pressure[n] = grain_cell ? std::max(P, T(0)) : T(0);
    return (tau - T(0.5)) / T(3);
  }

  /// Over the owned cells (every cell of a whole box): the ranks' counts add up to the serial ones.
  void count_grain_clips() {
    GrainClips c;
    for_each_owned_row([&](int y, int z) {
      const std::size_t first = std::size_t(grid().index(0, y, z));
      for (std::size_t k = first; k < first + std::size_t(grid().nx); ++k) {
        const std::uint8_t v = clip_[k];
        c.at_min += v == 1, c.at_max += v >= 2, c.unyielded += v == 3;
      }
    });
    grain_clips_ = c;
  }

  /// dst[x] = src[x - cx] along one row (x - cx wrapped into the row) for every cell that is not a
  /// wall; a wall cell keeps what dst holds. Branch-free, so that the loop vectorises.
  static void pull_row(T* __restrict dst, const T* __restrict src, const std::uint8_t* __restrict flag, int nx,
                       int cx) {
    auto pull = [&](int x, int from) { dst[x] = (flag[x] & kWall) ? dst[x] : src[from]; };
    const int first = cx > 0 ? 1 : 0, last = cx < 0 ? nx - 1 : nx;
    for (int x = first; x < last; ++x) pull(x, x - cx);
    if (cx > 0) pull(0, nx - 1);
    if (cx < 0) pull(nx - 1, 0);
  }

  void stream() {
    const Grid& g = grid();
    // Pull streaming of both colours into the fluid cells, a row and a direction at a time.
    const std::uint8_t* flags = flags_.data();
#pragma omp parallel for collapse(2) schedule(static) if (g.size() > 4096)
    for (int z = 0; z < g.nz; ++z) {
      for (int y = 0; y < g.ny; ++y) {
        const RowNeighbours nb(g, y, z);
        const std::size_t row = std::size_t(nb.row(0));
        for (int i = 0; i < L::Q; ++i) {
          const std::size_t from = std::size_t(nb.row(L::opposite(i)));
          pull_row(r_next_.dir(i) + row, r_.dir(i) + from, flags + row, g.nx, L::c[i][0]);
          pull_row(b_next_.dir(i) + row, b_.dir(i) + from, flags + row, g.nx, L::c[i][0]);
        }
      }
    }
    // Wall links: the population leaving into the wall (dir j) returns as i = opposite(j), with
    // the moving-wall momentum 6 w_i rho_k c_i.u_w of each colour. On a curved (staircase) wall
    // these terms do not sum to zero over a cell's links: the wall adds mass where its steps move
    // towards the fluid and takes it where they move away, as the free-surface walls do
    // (boundary/wall_sweep.hpp). Over the whole wall that nets out for the mixture but not for each
    // colour (the grains at the bottom, the liquid above: a drift of 1e-3 of each colour per
    // revolution of a drum, grains into liquid). Each colour's net is taken back from all the cells
    // of that colour in proportion to their share, through their rest populations (no momentum).
    // (Taking it back in the wall cell itself keeps every cell's mass but piles it up at the
    // steps: 2.4 times the grains' density in a 32-cell drum, and a bed at tau 700 blew up there.)
#pragma omp parallel for schedule(static) if (g.size() > 4096)
    for (std::size_t k = 0; k < links_.cells.size(); ++k) {
      const index_t n = links_.cells[k];
      const std::size_t m = std::size_t(n);
      const T rr = rho_r_[m], rb = rho_b_[m];
      double added = 0;
      for (index_t l = links_.offsets[k]; l < links_.offsets[k + 1]; ++l) {
        const WallLink& link = links_.links[std::size_t(l)];
        const int j = link.dir, i = L::opposite(j);
        const T moving = T(6 * L::w[i] * link.cu_wall * wall_speed_);
        r_next_(n, i) = r_(n, j) + rr * moving;
        b_next_(n, i) = b_(n, j) + rb * moving;
        added += double(moving);
      }
      wall_added_[2 * k] = double(rr) * added, wall_added_[2 * k + 1] = double(rb) * added;
    }
    // Exact sums over the owned cells (core/exact_sum.hpp; each row of the totals in order): the
    // result depends neither on the number of threads nor on the split over ranks.
    std::array<ExactSum, 4> sums;  // added R, added B, total R, total B
    for (std::size_t k = 0; k < links_.cells.size(); ++k)
      if (links_.counted.empty() || links_.counted[k])
        sums[0].add(wall_added_[2 * k]), sums[1].add(wall_added_[2 * k + 1]);
    if (global_sum_) global_sum_({sums.data(), 2}, {});
    const double add_r = sums[0].value(), add_b = sums[1].value();
    if (add_r != 0 || add_b != 0) {
      for_each_owned_row([&](int y, int z) {
        double tr = 0, tb = 0;
        for (int x = 0; x < g.nx; ++x) {
          const index_t n = g.index(x, y, z);
          if (!flags_.is_wall(n)) tr += double(rho_r_[std::size_t(n)]), tb += double(rho_b_[std::size_t(n)]);
        }
        sums[2].add(tr), sums[3].add(tb);
      });
      if (global_sum_) global_sum_({sums.data() + 2, 2}, {});
      const double total_r = sums[2].value(), total_b = sums[3].value();
      const double share_r = total_r > 0 ? add_r / total_r : 0.0, share_b = total_b > 0 ? add_b / total_b : 0.0;
      for_each_fluid_cell([&](int, index_t n, const RowNeighbours&) {
        const std::size_t m = std::size_t(n);
        const double rest_r = double(r_next_(n, 0)) - share_r * double(rho_r_[m]);
        const double rest_b = double(b_next_(n, 0)) - share_b * double(rho_b_[m]);
        r_next_(n, 0) = T(rest_r), b_next_(n, 0) = T(rest_b);
        if constexpr (kCarry) {
          carry_r_[m] += T(rest_r - double(r_next_(n, 0)));
          carry_b_[m] += T(rest_b - double(b_next_(n, 0)));
        }
      });
    }
    r_.swap(r_next_);
    b_.swap(b_next_);
  }

  ColourGradientSetup setup_;
  colour::DensityRatio density_;
  FlagField flags_;
  LinkList links_;
  PdfField<T> r_, b_, r_next_, b_next_;  ///< unshifted populations of each colour
  /// Float only: each cell's rounding of its colour masses, given back at the next step.
  static constexpr bool kCarry = std::is_same_v<T, float>;
  mutable std::vector<std::uint8_t> clip_;  ///< per cell: 0, 1 at tau_min, 2 at tau_max, 3 unyielded
  GrainClips grain_clips_{};
  double liquid_level_ = 1.0 / 3.0;
  double wall_speed_ = 1;
  ColourOutputs<T> outputs_{};
  AlignedBuffer<T> carry_r_, carry_b_;
  AlignedBuffer<T> phi_, rho_r_, rho_b_;  ///< of this step; wall cells next to the fluid hold their neighbours' mean
  std::array<AlignedBuffer<T>, 3> grad_, normal_, velocity_;
  std::array<AlignedBuffer<T>, 6> grad_rho_;  ///< grad rho_R, grad rho_B (density ratio only)
  std::vector<index_t> wet_walls_;
  std::vector<double> wall_added_;  ///< per wall-link cell: the mass of each colour its links added
  GlobalSum global_sum_;            ///< a rank's box: makes the step's sums global (set_global_sum)
};

}  // namespace lbm
