/// \brief How a run's steps are taken: serially on the whole box, or on MPI ranks, chosen once
/// when the run starts (choose_stepper). The run itself (run/run_loop.hpp) does not know which.
///
/// On ranks every rank steps the solver on its own block (parallel::Distributed). The stability
/// check combines the blocks' scans (no gather). The root also holds the whole box's solver,
/// never stepped: at each output and stop the blocks are gathered into it (sync), and the run
/// measures it as if it had taken the steps itself; each rank writes its piece of a snapshot and
/// of a checkpoint. So the outputs of a run on any number of ranks are those of the serial run
/// (tests/mpi/lbm_drum_mpi.py). Before each step, check, sync, snapshot and checkpoint the root
/// broadcasts what comes next (run/ranks.hpp RankCommand); the followers (follow) wait for it.
///
/// A Model (run/free_surface_model.hpp, run/colour_gradient_model.hpp) provides
///   types Solver (the whole box's), RankSolver (a rank's block's: its state arrays are the
///     Solver's, so one gathers into the other), StageTimes (static stage_times(solver): seconds
///     per stage), Fields (a step's per-cell outputs, Fields(cells)), Scan, Mass, Counts;
///   const Scene& sc;  static constexpr int kHalo;
///   parallel::Block block(comm) const;                 // this rank's block
///   parallel::Distributed<RankSolver> distributed(comm) const;
///   initial() const;                                   // the initial state, f(x, y, z)
///   static void step(X& x, S& s, double wall_speed, bool outputs, Fields&, Counts&);
///                                                      // x: s itself, or the Distributed holding s
///   static Scan scan(const Solver&, Mass&);            // the whole box
///   static Scan rank_check(Distributed&, Mass&);       // collective; combined on the root
///   static void rank_sync(Distributed&, Solver* whole, const Fields&, Fields* whole_fields,
///                         Counts& since_last, Counts* total);  // collective; the root's are set
///   static void gathered(Solver& whole, long step);    // after a sync
///   snapshot_arrays(const Solver&, const Fields&, lo, n) const;
///   bool snapshot_pieces() const;                      // on ranks: a piece per rank, or the whole box
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "lbm/io/checkpoint.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/run/checkpoint_files.hpp"
#include "lbm/run/ranks.hpp"
#include "lbm/run/scene_geometry.hpp"

namespace lbm::run {

/// The steps of a run of model M on the root (or the only rank): `whole` is the whole box's solver
/// the run measures, `fields` its per-cell outputs, `counts` what the steps counted.
template <class M>
class Stepper {
 public:
  using Solver = typename M::Solver;
  virtual ~Stepper() = default;
  /// Starts the followers (and their part of a restart from `restart`, the root's whole box
  /// holding the checkpoint's state at `step`), runs `steps()`, then stops them with its status.
  virtual int drive(const std::optional<std::string>& restart, long step, const std::function<int()>& steps) = 0;
  /// One step at the wall speed `speed` (spin-up); `outputs`: it writes the per-cell output fields.
  virtual void step(double speed, bool outputs) = 0;
  /// The whole box's state, fields and counts at `step` (no-op serially, and once per step).
  virtual void sync(long step) = 0;
  /// The stability scan and the mass at `step` (on ranks without a gather).
  virtual typename M::Scan check(long step, typename M::Mass& mass) = 0;
  /// A snapshot `name` of the series written as a piece per rank; returns its .pvti name, or
  /// nullopt where the whole box is written instead (serially, or where the model says so).
  virtual std::optional<std::string> snapshot_pieces(const std::string& name, const std::filesystem::path& dir) = 0;
  /// The solver's state with `c` (the run's own entries) as the checkpoint `path` under `out`.
  virtual void write_state(const std::filesystem::path& out, const std::filesystem::path& path, io::Checkpoint& c) = 0;
  /// The stage times of the solver that takes the steps (the root's block on ranks).
  virtual const typename M::StageTimes& stage_times() const = 0;
  /// The start-up and end-of-run lines of a run on ranks (nothing serially).
  virtual void print_layout(long check_every) const = 0;
  virtual void print_traffic(double wall_s) const = 0;
};

template <class M>
class SerialStepper final : public Stepper<M> {
 public:
  using Solver = typename M::Solver;
  SerialStepper(Solver& whole, typename M::Fields& fields, typename M::Counts& counts)
      : whole_(whole), fields_(fields), counts_(counts) {}
  int drive(const std::optional<std::string>&, long, const std::function<int()>& steps) override { return steps(); }
  void step(double speed, bool outputs) override { M::step(whole_, whole_, speed, outputs, fields_, counts_); }
  void sync(long) override {}
  typename M::Scan check(long, typename M::Mass& mass) override { return M::scan(whole_, mass); }
  std::optional<std::string> snapshot_pieces(const std::string&, const std::filesystem::path&) override {
    return std::nullopt;
  }
  void write_state(const std::filesystem::path&, const std::filesystem::path& path, io::Checkpoint& c) override {
    // Scratch slots (rewritten before they are read) cleared, so that two checkpoints of the
    // same state are bit-identical; every array is written from the solver's own memory.
    whole_.clear_scratch();
    add_state(c, whole_);
    write_serial_checkpoint(path, c);
  }
  const typename M::StageTimes& stage_times() const override { return M::stage_times(whole_); }
  void print_layout(long) const override {}
  void print_traffic(double) const override {}

 private:
  Solver& whole_;
  typename M::Fields& fields_;
  typename M::Counts& counts_;
};

template <class M>
class RankStepper final : public Stepper<M> {
 public:
  using Solver = typename M::Solver;
  /// The block's initialisation is collective (its sums), as the followers' is: it comes before a
  /// restart the root may refuse, which then stops them.
  RankStepper(const M& m, const parallel::Communicator& comm, Solver& whole, typename M::Fields& fields,
              typename M::Counts& counts)
      : m_(m), comm_(comm), d_(m.distributed(comm)), whole_(whole), fields_(fields), counts_(counts) {
    d_.initialise(m.initial());
    local_ = typename M::Fields(std::size_t(d_.solver().grid().size()));
  }
  int drive(const std::optional<std::string>& restart, long step, const std::function<int()>& steps) override {
    send_command(comm_, {RankOp::kStart});
    if (const std::string e = rank_restart(d_, restart); !e.empty())
      throw CaseError("--restart " + *restart + ": " + e);  // the followers are stopped with exit 2
    synced_ = step;  // the whole box holds the checkpoint's (or the initial) state
    const int rc = steps();
    send_command(comm_, {RankOp::kStop, 0, rc});
    return rc;
  }
  void step(double speed, bool outputs) override {
    send_command(comm_, {RankOp::kStep, outputs, 0, speed});
    M::step(d_, d_.solver(), speed, outputs, local_, since_);
    whole_.set_wall_speed(speed);
  }
  void sync(long step) override {
    if (synced_ == step) return;
    send_command(comm_, {RankOp::kSync});
    M::rank_sync(d_, &whole_, local_, &fields_, since_, &counts_);
    M::gathered(whole_, step);
    synced_ = step;
  }
  typename M::Scan check(long step, typename M::Mass& mass) override {
    if (synced_ == step) return M::scan(whole_, mass);
    send_command(comm_, {RankOp::kCheck});
    return M::rank_check(d_, mass);
  }
  std::optional<std::string> snapshot_pieces(const std::string& name, const std::filesystem::path& dir) override {
    if (!m_.snapshot_pieces()) return std::nullopt;
    return root_snapshot(comm_, name, [&](const std::string& stem) { return pieces(d_, m_, local_, dir, stem); });
  }
  void write_state(const std::filesystem::path& out, const std::filesystem::path& path, io::Checkpoint& c) override {
    root_checkpoint(d_, out, path, c);
  }
  const typename M::StageTimes& stage_times() const override { return M::stage_times(d_.solver()); }
  void print_layout(long check_every) const override { print_rank_layout(d_, M::kHalo, check_every); }
  void print_traffic(double wall_s) const override { print_rank_traffic(d_, wall_s); }

  /// Every rank's piece `stem` of a snapshot, in `dir` (write_rank_pieces); collective.
  static std::string pieces(parallel::Distributed<typename M::RankSolver>& d, const M& m, const typename M::Fields& f,
                            const std::filesystem::path& dir, const std::string& stem) {
    const parallel::Block& b = d.block();
    return write_rank_pieces(d.comm(), b, snapshot_geometry(m.sc), m.snapshot_arrays(d.solver(), f, b.halo, b.owned_n),
                             dir, stem);
  }

 private:
  const M& m_;
  const parallel::Communicator& comm_;
  parallel::Distributed<typename M::RankSolver> d_;  ///< this rank's block
  Solver& whole_;
  typename M::Fields& fields_;
  typename M::Counts& counts_;
  typename M::Fields local_;    ///< the block's per-cell outputs
  typename M::Counts since_{};  ///< counted since the last sync
  long synced_ = -1;            ///< the step the whole box was last gathered at
};

/// The stepper of the root's run: on ranks when the run has more than one, serially otherwise.
template <class M>
std::unique_ptr<Stepper<M>> choose_stepper(const M& m, typename M::Solver& whole, typename M::Fields& fields,
                                           typename M::Counts& counts) {
  const parallel::Communicator& comm = parallel::Session::world();
  if (comm.parallel()) return std::make_unique<RankStepper<M>>(m, comm, whole, fields, counts);
  return std::make_unique<SerialStepper<M>>(whole, fields, counts);
}

/// A rank other than the root: steps, checks, syncs and writes its pieces as the root commands,
/// until it says stop; returns the root's exit status.
template <class M>
int follow(const M& m, const std::optional<std::string>& restart, const std::filesystem::path& out) {
  const parallel::Communicator& comm = parallel::Session::world();
  parallel::Distributed<typename M::RankSolver> d = m.distributed(comm);
  d.initialise(m.initial());
  typename M::Fields f(std::size_t(d.solver().grid().size()));
  typename M::Counts since{};
  for (;;) {
    const RankCommand c = receive_command(comm);
    switch (c.op) {
      case RankOp::kStart:
        rank_restart(d, restart);  // the root reports an error, then stops every rank
        break;
      case RankOp::kStep:
        M::step(d, d.solver(), c.speed, c.outputs != 0, f, since);
        break;
      case RankOp::kCheck: {
        typename M::Mass mass{};
        M::rank_check(d, mass);
        break;
      }
      case RankOp::kSnapshot:
        RankStepper<M>::pieces(d, m, f, out / "vtk", std::string(c.name));
        break;
      case RankOp::kSync:
        M::rank_sync(d, nullptr, f, nullptr, since, nullptr);
        break;
      case RankOp::kCheckpoint:
        rank_checkpoint(d, out, std::string(c.name));  // the root reports an error
        break;
      case RankOp::kStop:
        return c.code;
    }
  }
}

/// Runs model `m` on every rank: the root runs `root()` (a run, whose stepper drives the others),
/// every other rank follows. If the root's run throws before it stopped the followers (a
/// checkpoint refused, an error past the guarded loop), they are stopped too, with exit 2 for a
/// refused case and 1 otherwise, and the error goes on.
template <class M, class Root>
int run_model(const M& m, const std::optional<std::string>& restart, const std::filesystem::path& out, Root root) {
  const parallel::Communicator& comm = parallel::Session::world();
  if (!comm.root()) return follow(m, restart, out);
  try {
    return root();
  } catch (const CaseError&) {
    if (comm.parallel()) send_command(comm, {RankOp::kStop, 0, 2});
    throw;
  } catch (...) {
    if (comm.parallel()) send_command(comm, {RankOp::kStop, 0, 1});
    throw;
  }
}

}  // namespace lbm::run
