/// \brief A liquid (or granular) phase under air as void: the single-phase lattice plus the
/// free-surface sweeps. One time step, in order:
///   1. boundary/wall_sweep           returning populations of the wall links of liquid cells
///   2. free_surface/mass_exchange    interface masses from the post-collision populations
///   3. free_surface/gas_reconstruction  populations that stream in from the gas (rho_G = rho_0)
///   4. collision/stream_collide_fast  fluid and interface cells (fill-weighted force, vectorised over
///      runs of fluid cells): in place, the AA pattern's even or odd step (field/inplace_pdf.hpp),
///      or from A to B and swap (the two-lattice layout)
///   5. free_surface/cell_conversion  conversions, refilling, excess mass
/// Gas and wall cells are never collided. Every sweep but the kernel reads and writes the populations
/// through the layout's operator()(cell, i), "population i that the cell sent", which is a
/// one-to-one map of (cell, i) onto the stored slots in either layout: the two layouts run the
/// same arithmetic on the same values, step for step. Mass = sum_fluid rho + sum_interface m is conserved to
/// round-off; the wall's net mass of each step is taken back from the fluid cells.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <type_traits>
#include <utility>

#include "lbm/boundary/link_list.hpp"
#include "lbm/boundary/momentum_exchange.hpp"
#include "lbm/boundary/wall_sweep.hpp"
#include "lbm/collision/collision_models.hpp"
#include "lbm/collision/equilibrium.hpp"
#include "lbm/collision/moments.hpp"
#include "lbm/collision/stream_collide.hpp"
#include "lbm/collision/stream_collide_fast.hpp"
#include "lbm/field/inplace_pdf.hpp"
#include "lbm/free_surface/cell_conversion.hpp"
#include "lbm/free_surface/cell_types.hpp"
#include "lbm/free_surface/gas_reconstruction.hpp"
#include "lbm/free_surface/mass_exchange.hpp"
#include "lbm/solver/lattice_solver.hpp"

namespace lbm {

/// The stream-collide kernel a FreeSurfaceSolver steps with: the vectorised one, or the readable
/// reference (collision/stream_collide.hpp), the tests' oracle and the benchmark's baseline.
enum class Kernel { kFast, kReference };

/// How a FreeSurfaceSolver stores its populations: one set streamed in place by the AA pattern
/// (2 x 19 values moved per cell and step; a serial run), or two lattices A -> B (3 x 19 with the
/// write-allocate; the reference kernel, and the MPI ranks, whose halo exchange sends a cell's
/// populations as its own slots: parallel/halo_exchange.hpp).
enum class Layout { kInPlace, kTwoLattice };

/// Wall-clock seconds spent in each stage of a FreeSurfaceSolver's steps.
struct FreeSurfaceStageTimes {
  double walls = 0, mass_exchange = 0, gas_reconstruction = 0, stream_collide = 0, conversions = 0, active_rows = 0;
};

template <Real T, class Collision, class Rheology, Kernel K = Kernel::kFast,
          Layout Lay = K == Kernel::kFast ? Layout::kInPlace : Layout::kTwoLattice>
class FreeSurfaceSolver {
 public:
  using L = D3Q19;
  static constexpr bool kInPlace = Lay == Layout::kInPlace;
  static_assert(K == Kernel::kFast || !kInPlace, "the reference kernel pulls from A into B");
  /// The populations' storage (operator()(cell, i): population i that the cell sent).
  using Populations = std::conditional_t<kInPlace, InPlacePdf<T>, PdfField<T>>;

  FreeSurfaceSolver(const SolverSetup& setup, Collision collision, Rheology rheology, FreeSurfaceParams fs = {})
      : setup_(setup),
        fs_params_(fs),
        collision_(collision),
        rheology_(rheology),
        flags_(setup.grid),
        a_(setup.grid),
        b_(kInPlace ? PdfField<T>() : PdfField<T>(setup.grid)) {
    flag_walls(setup.walls, flags_, setup.placement);
    links_ = build_links(setup.walls, flags_, setup.wall_scheme, setup.placement);
    const std::size_t n = std::size_t(setup.grid.size());
    fields_.mass = AlignedBuffer<double>(n, 0.0);
    fields_.fill = AlignedBuffer<T>(n, T(0));
    fields_.conv = AlignedBuffer<std::uint8_t>(n, 0);
    fields_.share = AlignedBuffer<double>(n, 0.0);
    fields_.after = AlignedBuffer<std::uint8_t>(n, 0);
    fields_.touched = AlignedBuffer<std::uint8_t>(n, 0);
    fields_.overburden = AlignedBuffer<T>(n, T(0));
    fields_.changed_at = AlignedBuffer<std::int32_t>(n, -(1 << 30));
    if (setup.store_tau) tau_ = AlignedBuffer<T>(n, T(1));
  }

  /// Sets the liquid: cells with fill >= 1 are fluid, 0 < fill < 1 interface (m = fill rho), 0 gas;
  /// a fluid cell that touches gas is made interface, so the interface is closed.
  void initialise(const std::function<LiquidState(int, int, int)>& state) {
    const Grid& g = setup_.grid;
    std::vector<LiquidState> st(std::size_t(g.size()));
    for (index_t n = 0; n < g.size(); ++n) {
      if (flags_.is_wall(n)) continue;
      const auto [x, y, z] = g.coords(n);
      st[std::size_t(n)] = state(x, y, z);
      const double phi = st[std::size_t(n)].fill;
      flags_[n] = phi >= 1.0 ? kFluid : (phi > 0.0 ? kInterface : kGas);
    }
    for (index_t n = 0; n < g.size(); ++n) {
      if (!flags_.is_fluid(n)) continue;
      const auto [x, y, z] = g.coords(n);
      bool gas = false;
      for (int i = 1; i < L::Q; ++i)
        gas = gas || (flags_[g.neighbour(x, y, z, L::c[i][0], L::c[i][1], L::c[i][2])] & kGas);
      if (gas) flags_[n] = kInterface;  // full interface cell
    }
    for (index_t n = 0; n < g.size(); ++n) {
      const LiquidState& s = st[std::size_t(n)];
      if (!flags_.is_liquid(n)) {
        for (int i = 0; i < L::Q; ++i) a_(n, i) = T(0);
        continue;
      }
      const double phi = flags_.is_fluid(n) ? 1.0 : std::min(1.0, s.fill);
      set_stored_equilibrium(a_, n, Macro{s.rho, s.ux, s.uy, s.uz}, phi, body(0));
      fields_.mass[std::size_t(n)] = phi * cell_density_double(a_, n);
      fields_.fill[std::size_t(n)] = T(phi);
    }
    fields_.active.rebuild(flags_);
    set_reference_density(links_, [&](index_t n) { return flags_.is_liquid(n) ? cell_density_double(a_, n) : 1.0; });
  }

  void step() {
    if constexpr (kInPlace) a_.from_cellwise(steps_ % 2 == 1);  // after visit_state(): step 0 is even
    using Clock = std::chrono::steady_clock;
    auto t = Clock::now();
    auto lap = [&](double& into) {
      const auto now = Clock::now();
      into += std::chrono::duration<double>(now - t).count();
      t = now;
    };
    // The post-collision state of the last step carries that step's force; this step's collision
    // uses its own (they differ only in a rotating frame, collision/body_force.hpp).
    const BodyForce last = body(steps_ > 0 ? steps_ - 1 : 0), now = body(steps_);
    const BodyForce& accel = last;
    ExactSum wall_mass;
    apply_walls(links_, a_, wall_speed_, accel, imbalance_, &flags_, &wall_mass, &setup_.contact, fields_.fill.data());
    lap(times_.walls);
    list_interface_cells(flags_, fields_);
    exchange_mass(a_, flags_, fields_);
    lap(times_.mass_exchange);
    reconstruct_from_gas(a_, flags_, fields_, accel);
    lap(times_.gas_reconstruction);
    KernelParams params = setup_.kernel;
    params.ax = now.a[0], params.ay = now.a[1], params.az = now.a[2], params.body = now;
    std::int64_t fluid = count_fluid();
    if (global_sum_) global_sum_({&wall_mass, 1}, {&fluid, 1});  // a rank's box: the sums over every rank
    // A blow-up's non-finite wall mass is not spread over every fluid cell: the cells that hold
    // it stay where they are, for the stability check to name (ExactSum::valid).
    params.rest_shift =
        (setup_.conserve_mass && fluid > 0 && wall_mass.valid()) ? wall_mass.value() / double(fluid) : 0.0;
    T* tau = tau_.size() ? tau_.data() : nullptr;
    StepOutputs<T> out = outputs_;
    if (tau) out.tau = tau;
    const T* fill = fields_.fill.data();
    const T* overburden = fields_.overburden.data();
    if constexpr (kInPlace) {
      clips_ = a_.after_even()
                   ? stream_collide_fast<Streaming::kAAOdd>(nullptr, a_.slots(), flags_, fields_.active, collision_,
                                                            rheology_, params, tau, out, fill, overburden)
                   : stream_collide_fast<Streaming::kAAEven>(nullptr, a_.slots(), flags_, fields_.active, collision_,
                                                             rheology_, params, tau, out, fill, overburden);
      a_.stepped();
    } else {
      if constexpr (K == Kernel::kReference)
        clips_ = stream_collide_reference<T>(a_, b_, flags_, collision_, rheology_, params, tau, out, fill, overburden,
                                             &fields_.active);
      else
        clips_ = stream_collide_fast<Streaming::kPull>(&a_, b_, flags_, fields_.active, collision_, rheology_, params,
                                                       tau, out, fill, overburden);
      a_.swap(b_);
    }
    lap(times_.stream_collide);
    fields_.step = std::int32_t(steps_);
    conversions_ =
        convert_cells(a_, flags_, fields_, fs_params_, now, setup_.placement, global_sum_ ? &global_sum_ : nullptr);
    lap(times_.conversions);
    fields_.active.update(flags_);
    lap(times_.active_rows);
    ++steps_;
  }
  void run(long n) {
    for (long k = 0; k < n; ++k) step();
  }

  /// Total mass: fluid cells' density plus interface cells' mass of the owned cells, summed
  /// exactly (core/exact_sum.hpp), so it depends neither on the number of threads nor, once the
  /// ranks' sums are added, on the split of the box (owned_mass()).
  double total_mass() const { return owned_mass().value(); }
  ExactSum owned_mass() const {
    ExactSum sum;
    const Grid& g = setup_.grid;
    const BoxPlacement& box = setup_.placement;
    const ActiveRows& rows = fields_.active;
    for (int r = 0; r < rows.rows(); ++r) {
      if (!box.owns(g, box.halo[0], r % g.ny, r / g.ny)) continue;
      for (int x = rows.lo(r); x <= rows.hi(r); ++x) sum.add(mass(index_t(r) * g.nx + x));
    }
    return sum;
  }

  /// On a rank's box: called twice per step, with the walls' net mass and the fluid cells, then
  /// with the isolated cells' pool and counts (free_surface/cell_conversion.hpp), each summed
  /// over the owned cells; it must make them the sums over every rank (parallel/distributed.hpp).
  void set_global_sum(GlobalSum f) { global_sum_ = std::move(f); }
  /// On a rank's box, after its halo was overwritten by the neighbours' cells: the active rows
  /// are rebuilt, as after a checkpoint is loaded (which continues bit for bit).
  void halo_loaded() { fields_.active.rebuild(flags_); }
  const SolverSetup& setup() const { return setup_; }
  /// Mass of a cell: its density if fluid, its tracked mass m if interface, 0 otherwise.
  double mass(index_t n) const {
    if (flags_.is_fluid(n)) return cell_density_double(a_, n);
    return flags_.is_interface(n) ? fields_.mass[std::size_t(n)] : 0.0;
  }
  /// Force and torque (about `centre`) of the liquid on the walls by momentum exchange, from the
  /// state between two steps (boundary/momentum_exchange.hpp); lattice units.
  WallLoad wall_load(const Vec3& centre) const {
    return lbm::wall_load(links_, a_, wall_speed_, state_body(), centre, nullptr, &flags_, &setup_.contact,
                          fields_.fill.data());
  }

  /// Bytes of every per-cell field and list the solver holds (the populations, flags,
  /// free-surface fields, tau, wall links): what a run's memory should be.
  std::size_t field_bytes() const {
    const std::size_t links = links_.links.size() * sizeof(WallLink) +
                              (links_.cells.size() + links_.offsets.size()) * sizeof(index_t) +
                              links_.rho_ref.size() * sizeof(double);
    return a_.bytes() + b_.bytes() + flags_.bytes() + fields_.mass.bytes() + fields_.fill.bytes() +
           fields_.conv.bytes() + fields_.share.bytes() + fields_.after.bytes() + fields_.touched.bytes() +
           fields_.overburden.bytes() + fields_.changed_at.bytes() + tau_.bytes() + links +
           imbalance_.capacity() * sizeof(double);
  }

  /// Cells the sweeps visit this step (liquid and the gas next to it).
  index_t active_cells() const { return fields_.active.cells(); }

  /// The force the state between steps carries (that of the last step's collision).
  BodyForce state_body() const { return body(steps_ > 0 ? steps_ - 1 : 0); }
  /// The angle the drum's own frame has turned in the steps so far (0 in the lab frame).
  double frame_angle() const { return setup_.frame.active() ? setup_.frame.angle(steps_) : 0.0; }
  /// Density and velocity of a liquid cell (collision/moments.hpp; the force is fill-weighted).
  Macro macro(index_t n) const {
    return stored_macro(a_, n, flags_.is_interface(n) ? double(fields_.fill[std::size_t(n)]) : 1.0, state_body());
  }
  Macro macro(int x, int y, int z) const { return macro(setup_.grid.index(x, y, z)); }

  const Grid& grid() const { return setup_.grid; }
  const FlagField& flags() const { return flags_; }
  /// The halo exchange on MPI ranks (parallel/halo_exchange.hpp) sends the populations only for
  /// the liquid cells: a gas or wall cell's are scratch (clear_scratch).
  static bool halo_sparse(const char* name) { return std::strncmp(name, "pdf_", 4) == 0; }
  bool halo_cell(index_t n) const { return flags_.is_liquid(n); }
  const FreeSurfaceFields<T>& surface() const { return fields_; }
  const Populations& populations() const { return a_; }
  const ClipCounts& clips() const { return clips_; }
  const ConversionCounts& conversions() const { return conversions_; }
  /// Wall-clock seconds spent in each stage of the step so far.
  using StageTimes = FreeSurfaceStageTimes;
  const StageTimes& stage_times() const { return times_; }
  long step_count() const { return steps_; }
  void set_wall_speed(double s) { wall_speed_ = s; }
  void set_outputs(const StepOutputs<T>& o) { outputs_ = o; }
  const T* tau_field() const { return tau_.size() ? tau_.data() : nullptr; }
  Rheology& rheology() { return rheology_; }

  /// Every array the future of the run depends on, by name: v(name, pointer, count) for the
  /// populations (one array per direction: population i that each cell sent, in either layout),
  /// flags, masses, fills and the per-cell tau. The other fields are rebuilt or rewritten each step
  /// before they are read, so a state saved and loaded through this visitor continues bit for bit
  /// (run/free_surface_run_impl.hpp stores it in a checkpoint), whichever layout wrote it and reads it. In place,
  /// the slots are rearranged into the two-lattice order (InPlacePdf::to_cellwise), which the
  /// next step (or state_loaded) undoes.
  template <class Visitor>
  void visit_state(Visitor&& v) {
    const std::size_t n = std::size_t(setup_.grid.size());
    static const char* names[L::Q] = {"pdf_00", "pdf_01", "pdf_02", "pdf_03", "pdf_04", "pdf_05", "pdf_06",
                                      "pdf_07", "pdf_08", "pdf_09", "pdf_10", "pdf_11", "pdf_12", "pdf_13",
                                      "pdf_14", "pdf_15", "pdf_16", "pdf_17", "pdf_18"};
    if constexpr (kInPlace) a_.to_cellwise();
    for (int i = 0; i < L::Q; ++i) v(names[i], pdf().dir(i), n);
    v("flags", flags_.data(), n);
    v("mass", fields_.mass.data(), n);
    v("fill", fields_.fill.data(), n);
    if (tau_.size()) v("tau", tau_.data(), n);
  }
  /// Sets the populations of gas and wall cells to 0. They are scratch (the wall sweep and the gas
  /// reconstruction rewrite every slot that is read), so the run goes on unchanged; a checkpoint
  /// then stores the same arrays for the same state.
  void clear_scratch() {
    const Grid& g = setup_.grid;
#pragma omp parallel for schedule(static) if (g.size() > 4096)
    for (index_t n = 0; n < g.size(); ++n)
      if (!flags_.is_liquid(n))
        for (int i = 0; i < L::Q; ++i) a_(n, i) = T(0);
  }

  /// After the arrays of visit_state() were loaded: the derived state, and the step counter.
  void state_loaded(long steps) {
    if constexpr (kInPlace) a_.from_cellwise(steps % 2 == 1);  // step 0 is even
    fields_.active.rebuild(flags_);
    steps_ = steps;
  }

  /// True if every liquid cell's populations and mass are finite.
  bool all_finite() const {
    for (index_t n = 0; n < setup_.grid.size(); ++n) {
      if (!flags_.is_liquid(n)) continue;
      if (!std::isfinite(mass(n))) return false;
      for (int i = 0; i < L::Q; ++i)
        if (!std::isfinite(a_(n, i))) return false;
    }
    return true;
  }

 private:
  /// The stored slots.
  PdfField<T>& pdf() {
    if constexpr (kInPlace)
      return a_.slots();
    else
      return a_;
  }
  /// Fluid cells among the owned ones.
  std::int64_t count_fluid() const {
    std::int64_t fluid = 0;
    const Grid& g = setup_.grid;
    const ActiveRows& rows = fields_.active;
    const BoxPlacement& box = setup_.placement;
#pragma omp parallel for schedule(static) reduction(+ : fluid) if (g.size() > 4096)
    for (int r = 0; r < rows.rows(); ++r) {
      if (!box.owns(g, box.halo[0], r % g.ny, r / g.ny)) continue;
      for (int x = rows.lo(r); x <= rows.hi(r); ++x) fluid += flags_.is_fluid(index_t(r) * g.nx + x);
    }
    return fluid;
  }
  /// The body force of step n (collision/body_force.hpp): gravity, and in the drum's own frame the
  /// inertial forces of that step.
  BodyForce body(long n) const {
    if (!setup_.frame.active()) {
      const double a[3] = {setup_.kernel.ax, setup_.kernel.ay, setup_.kernel.az};
      return BodyForce(a);
    }
    return setup_.frame.body(n, setup_.placement.origin[0], setup_.placement.origin[1]);
  }

  SolverSetup setup_;
  FreeSurfaceParams fs_params_;
  Collision collision_;
  Rheology rheology_;
  FlagField flags_;
  Populations a_;
  PdfField<T> b_;  ///< the two-lattice layout's B (empty in place)
  LinkList links_;
  FreeSurfaceFields<T> fields_;
  AlignedBuffer<T> tau_;
  std::vector<double> imbalance_;
  StepOutputs<T> outputs_{};
  ClipCounts clips_{};
  ConversionCounts conversions_{};
  StageTimes times_{};
  double wall_speed_ = 1.0;
  long steps_ = 0;
  GlobalSum global_sum_;
};

}  // namespace lbm
