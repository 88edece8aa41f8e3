/// \brief A solver on a rank's block: the redundant-halo scheme.
///
/// Each rank runs the unchanged serial solver (free surface or colour gradient) on its box (owned
/// block plus `width` halo layers, parallel/decomposition.hpp). A step computes every cell of the
/// box; the cells near the box's edge see wrapped, wrong neighbours, and that error moves inward
/// by a bounded number of cells per step (the dependency radius of one step of the model:
/// kFreeSurfaceHalo, kColourGradientHalo). With the halo at least that wide, every owned cell is
/// computed exactly as in the serial run, and then one exchange per step
/// (parallel/halo_exchange.hpp) makes the halo the serial state again. No update is sent back:
/// excess mass a halo cell gives to an owned one is computed by both ranks. The only global
/// couplings of a step are sums (free surface: the walls' net mass and the count of fluid cells,
/// the isolated cells' pool; colour gradient: the liquid's pressure level and each colour's wall
/// mass and total), made exact and order-free (core/exact_sum.hpp), so the fields are
/// bit-identical to the serial run for any number of ranks (tests/mpi/).
#pragma once

#include <array>
#include <chrono>
#include <functional>
#include <utility>

#include "lbm/parallel/communicator.hpp"
#include "lbm/parallel/decomposition.hpp"
#include "lbm/parallel/halo_exchange.hpp"
#include "lbm/solver/colour_gradient_solver.hpp"
#include "lbm/solver/free_surface_solver.hpp"

namespace lbm::parallel {

/// Halo layers the free-surface step needs. A pass that reads neighbours spreads the edge error
/// one cell inward; traced through the step, the longest chain is: stream-collide (the pulled
/// slots of the wall sweep and the gas reconstruction are wrong one cell in, so the new
/// populations two cells in), the marking (a cell's own new mass and density), the closing of the
/// interface (its neighbours' marks), which cells are liquid after the step, each converting
/// cell's receivers (its neighbours' "after"), and the gathering of the shares (its neighbours'
/// shares): five cells. tests/mpi/ checks that 5 is bit-identical (3 was enough in its 600-step
/// scans on 2 and 4 ranks, where that longest chain did not occur) and that 1 is not.
inline constexpr int kFreeSurfaceHalo = 5;

/// Halo layers the colour-gradient step needs (solver/colour_gradient_solver.hpp), traced the
/// same way: the wall cells' mean phi (their neighbours), grad phi and the normal (phi of the
/// neighbours), the curvature and the link-consistent density gradients in the collision (the
/// neighbours' normals and gradients), and the streaming (the neighbours' populations): four
/// cells. tests/mpi/ checks that 4 is bit-identical and that 1 is not.
inline constexpr int kColourGradientHalo = 4;

/// The setup of the solver on block `b` of the global setup `global` (SolverSetup or
/// ColourGradientSetup).
template <class Setup>
Setup local_setup(const Setup& global, const Block& b) {
  Setup s = global;
  s.grid = b.local();
  s.placement.origin = b.origin();
  s.placement.halo = b.halo;
  s.placement.extent = {b.global.nx, b.global.ny, b.global.nz};
  return s;
}

/// A function of global cell coordinates seen from the local box (wrapped into the global box).
template <class F>
auto at_global(const Block& b, F f) {
  return [b, f](int x, int y, int z) {
    const auto [gx, gy, gz] = b.global_cell(x, y, z);
    return f(gx, gy, gz);
  };
}

template <class Solver>
class Distributed {
 public:
  template <class Setup, class... Args>
  Distributed(const Setup& global, const Block& b, const Communicator& comm, Args&&... args)
      : block_(b), comm_(comm), halo_(b, comm), solver_(local_setup(global, b), std::forward<Args>(args)...) {
    if (comm.parallel() || !b.whole())
      solver_.set_global_sum([this](std::span<ExactSum> sums, std::span<std::int64_t> counts) {
        for (ExactSum& s : sums) s = comm_.sum(s);
        for (std::int64_t& c : counts) c = comm_.sum(c);
      });
  }

  template <class F>
  void initialise(F global_state) {
    solver_.initialise(at_global(block_, global_state));
    exchange();
  }
  void step() {
    solver_.step();
    exchange();
  }
  void run(long n) {
    for (long k = 0; k < n; ++k) step();
  }
  /// After the owned cells were set from outside (a checkpoint): the halo from the neighbours.
  void exchange() {
    if (block_.whole()) return;
    const auto t0 = std::chrono::steady_clock::now();
    halo_.exchange(solver_);
    const auto t1 = std::chrono::steady_clock::now();
    solver_.halo_loaded();
    const auto t2 = std::chrono::steady_clock::now();
    exchange_s_ += std::chrono::duration<double>(t2 - t0).count();
    rows_s_ += std::chrono::duration<double>(t2 - t1).count();
  }
  /// Of exchange_seconds(): the rebuild of the active rows after the halo changed.
  double rows_seconds() const { return rows_s_; }
  /// Wall-clock seconds this rank spent in exchange() (the halo messages, the waiting for the
  /// neighbours, and the rebuild of the active rows).
  double exchange_seconds() const { return exchange_s_; }
  /// The global mass (exact, the same as the serial run's). Free surface.
  double total_mass() const { return comm_.sum(solver_.owned_mass()).value(); }
  /// The global mass of each colour (exact, the same as the serial run's). Colour gradient.
  std::array<double, 2> masses() const {
    const auto m = solver_.owned_masses();
    return {comm_.sum(m[0]).value(), comm_.sum(m[1]).value()};
  }

  Solver& solver() { return solver_; }
  const Solver& solver() const { return solver_; }
  const Block& block() const { return block_; }
  const Communicator& comm() const { return comm_; }
  const HaloExchange& halo() const { return halo_; }

 private:
  Block block_;
  const Communicator& comm_;
  HaloExchange halo_;
  Solver solver_;
  double exchange_s_ = 0, rows_s_ = 0;
};

}  // namespace lbm::parallel
