/// \brief The run of a case, whatever its model (run/free_surface_run_impl.hpp for the free surface,
/// run/colour_gradient_run.cpp for two resolved fluids) and however its steps are taken (serially
/// or on MPI ranks, run/stepper.hpp, chosen once): the start-up table, the output directory's first
/// files, steps in chunks of run.output_interval with the stability check every kCheckEvery
/// steps, an output at the end of each chunk, snapshots, checkpoints, the steady test of
/// run.until_steady, SIGINT/SIGTERM (exit 130) and an output that cannot be written (exit 4).
///
/// A run derives from RunLoop<Run> (CRTP: no virtual call in the loop) and provides
///   Solver s_;                              // the whole box, as the figures read it
///   std::unique_ptr<Stepper<Model>> stepper_;
///   static constexpr const char* kAmbient;  // the ambient model's name
///   static constexpr double kFormatVersion;  // of its checkpoints
///   std::string series_header() const;      // the time series' first line
///   void print_start() const; void print_done(double wall_s) const;  // its lines of the table
///   int check(long step);                   // 0, or the exit status of an unstable run
///   void output(long step);                 // figures, time-series row (then end_output)
///   void progress(long step);
///   void checkpoint_entries(io::Checkpoint&);  // the run's own numbers in a checkpoint
///   void restore_run(const io::Checkpoint&);   // and back, on --restart
///   void finish(const std::string& status, long steps, const std::string& message);
///   void record_initial_mass();             // at the start of a run that is not a restart
///   std::string unsound() const;            // why the run so far was not sound ("" if it was)
///   const char* precision() const;
///   std::vector<io::CellArray> whole_snapshot();  // the fields of the whole box's snapshot
/// Touches only the run's output directory.
#pragma once

#include <omp.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "lbm/io/atomic_file.hpp"
#include "lbm/io/checkpoint.hpp"
#include "lbm/io/vti_writer.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/run/checkpoint_files.hpp"
#include "lbm/run/machine.hpp"
#include "lbm/run/runner.hpp"
#include "lbm/run/scene_geometry.hpp"
#include "lbm/run/signals.hpp"
#include "lbm/run/stepper.hpp"
#include "lbm/run/summary_json.hpp"

namespace lbm::run {

template <class Run>
class RunLoop {
 protected:
  /// The stability check runs every kCheckEvery steps (and at every output): a run that goes
  /// unstable is stopped within that many steps of its first non-finite or out-of-bounds value.
  static constexpr long kCheckEvery = 50;

  RunLoop(const Case& c, const Scene& sc, const RunOptions& o) : case_(c), sc_(sc), opt_(o), u_(sc.disc.units) {}

  const Case& case_;
  const Scene& sc_;
  RunOptions opt_;
  UnitConverter u_;
  std::ofstream ts_;                   ///< timeseries.csv
  std::vector<double> recent_angles_;  ///< the drum's angles at the last outputs
  long step_ = 0, outputs_ = 0, checkpoints_ = 0;
  double compute_s_ = 0;
  std::vector<std::pair<double, std::string>> series_;  ///< the .pvd series: time, snapshot file
  Clock::time_point t0_ = Clock::now();
  std::optional<double> steady_time_;

  Run& self() { return static_cast<Run&>(*this); }
  const Run& self() const { return static_cast<const Run&>(*this); }

  /// Runs the case: the followers of a run on ranks start with it and stop with its exit status
  /// (exit 4 for an output that cannot be written).
  int run() {
    Run& r = self();
    return r.stepper_->drive(opt_.restart, step_, [&] { return guarded([&] { return run_steps(); }); });
  }

  /// The start-up table, the run, and the lines at its end.
  int run_steps() {
    Run& r = self();
    if (!opt_.quiet) {
      print_header(Run::kAmbient);
      r.stepper_->print_layout(kCheckEvery);
      r.print_start();
    }
    prepare_output(r.precision());
    if (const int rc = start_and_loop(r.series_header()); rc) return rc;
    if (!opt_.quiet) {
      const double wall = seconds_since(t0_);
      r.print_done(wall);
      r.stepper_->print_traffic(wall);
    }
    return 0;
  }

  /// One step: the wall's spin-up, and on the last step before an output the per-cell output fields.
  void advance(bool last_of_chunk) {
    Run& r = self();
    r.stepper_->step(wall_speed(sc_, step_), last_of_chunk);
  }
  /// The whole box's state at this step (on ranks: gathered, once per step).
  void sync() { self().stepper_->sync(step_); }

  /// Runs `body` (the start and the loop); an output that cannot be written (a full disk, a
  /// directory that is not writable) stops the run with exit 4: it does not go on computing results
  /// it cannot save, and its last good checkpoint is kept.
  template <class Body>
  int guarded(Body body) {
    try {
      return body();
    } catch (const WriteError& e) {
      return stop_on_write_error(e.what());
    } catch (const std::filesystem::filesystem_error& e) {  // the output directories
      return stop_on_write_error(e.what());
    }
  }

  /// The first lines of the start-up table: version, precision, threads, case, scene, material,
  /// ambient model, the scene's description and the discretisation.
  void print_header(const char* ambient) const {
    const Run& r = self();
    fmt::print("lbm_drum {} ({}) | precision {} | {} OpenMP threads\n", LBM_VERSION, LBM_GIT_HASH, r.precision(),
               omp_get_max_threads());
    fmt::print("case {} | scene {} | material {} | ambient {}\n", case_.source(), sc_.kind_name,
               case_.text("material.model"), ambient);
    fmt::print("{}{}", sc_.description, sc_.disc.table());
  }

  /// The folders, case.resolved.toml, walls.vtp and run_info.toml.
  void prepare_output(const char* precision) {
    std::filesystem::create_directories(opt_.out / "vtk");
    std::filesystem::create_directories(opt_.out / "checkpoint");
    write_file_atomic(opt_.out / "case.resolved.toml", case_.resolved_toml(sc_.derived));
    io::write_vtp((opt_.out / "walls.vtp").string(), wall_mesh(case_, sc_));
    write_file_atomic(
        opt_.out / "run_info.toml",
        fmt::format("version = \"{}\"\ngit_hash = \"{}\"\nthreads = {}\nmpi_ranks = {}\nprecision = \"{}\"\n"
                    "command_line = \"{}\"\nrestarted_from = \"{}\"\n",
                    LBM_VERSION, LBM_GIT_HASH, omp_get_max_threads(), parallel::Session::world().size(), precision,
                    opt_.command_line, opt_.restart ? *opt_.restart : std::string()));
  }

  /// The whole run after the start-up table: the time series opened (on a restart cut back to the
  /// checkpoint's step, else with its header, the first check and output), the loop, the last
  /// checkpoint and summary, and the warning of a run that was not sound. 0 or an exit status.
  int start_and_loop(const std::string& header) {
    Run& r = self();
    t0_ = Clock::now();
    const std::filesystem::path path = opt_.out / "timeseries.csv";
    if (opt_.restart) {
      keep_timeseries_up_to(path, step_, header);
      ts_.open(path, std::ios::app);
      if (!opt_.quiet) fmt::print("restarted from {} at step {} (t = {:.6g} s)\n", *opt_.restart, step_, step_ * u_.dt);
    } else {
      ts_.open(path);
      ts_ << header;
      r.record_initial_mass();
      if (const int rc = r.check(0); rc) return rc;
      r.output(0);
    }
    if (const int rc = loop(); rc) return rc;
    write_checkpoint();
    r.finish("ok", step_, "");
    if (const std::string u = r.unsound(); !u.empty())
      fmt::print(stderr, "lbm_drum: warning: the run was not sound: {}\n", u);
    return 0;
  }

  /// From step_ to the end of the run (or to a steady state): 0, or the status of check() or of
  /// an interrupt.
  int loop() {
    Run& r = self();
    auto last_progress = Clock::now();
    const double progress_every = case_.real("run.progress_interval");
    const double checkpoint_steps = std::max(
        1.0, u_.time_to_lattice(case_.real_or_auto("run.checkpoint_interval").value_or(sc_.steps * u_.dt / 10)));
    while (step_ < sc_.steps) {
      // Output k falls on the step nearest k * run.output_interval (and the last on the end).
      const long next = std::min(sc_.steps, std::max(step_ + 1, std::lround(double(outputs_ + 1) * sc_.output_steps)));
      while (step_ < next) {
        // The steps' own time (the MLUPS of the progress line and the summary), from the first
        // step on: the stability checks and outputs between them are not counted.
        const auto c0 = Clock::now();
        advance(step_ + 1 == next);
        ++step_;
        compute_s_ += seconds_since(c0);
        if (interrupted()) return interrupt();
        if (step_ % kCheckEvery == 0 && step_ < next)
          if (const int rc = r.check(step_); rc) return rc;
        if (step_ % 64 == 0 && seconds_since(last_progress) > progress_every) {
          r.progress(step_);
          last_progress = Clock::now();
        }
      }
      if (const int rc = r.check(step_); rc) return rc;
      r.output(step_);
      ++outputs_;
      if (case_.flag("run.until_steady") && !steady_time_ && steady()) {
        steady_time_ = step_ * u_.dt;
        if (!opt_.quiet)
          fmt::print(
              "steady at t = {:.4g} s: the angle swung by less than {} deg over the last "
              "quarter revolution\n",
              *steady_time_, case_.real("run.steady_tolerance_deg"));
        break;
      }
      if (step_ < sc_.steps && double(step_) >= double(checkpoints_ + 1) * checkpoint_steps) {
        while (double(step_) >= double(checkpoints_ + 1) * checkpoint_steps) ++checkpoints_;
        write_checkpoint();
      }
    }
    return 0;
  }

  int stop_on_write_error(const std::string& why) {
    Run& r = self();
    std::error_code ec;
    const std::vector<std::filesystem::path> saved = std::filesystem::is_directory(opt_.out / "checkpoint", ec)
                                                         ? list_checkpoints(opt_.out / "checkpoint")
                                                         : std::vector<std::filesystem::path>{};
    const std::string next =
        saved.empty() ? "No checkpoint was written yet: free space, or choose a writable --out, and run again."
                      : fmt::format("The last good checkpoint is kept: free space and continue with --restart {}",
                                    saved.back().string());
    const std::string msg =
        fmt::format("{}; the run stopped at step {} (t = {:.6g} s) rather than compute results it cannot save. {}", why,
                    step_, step_ * u_.dt, next);
    fmt::print(stderr, "lbm_drum: {}\n", msg);
    try {
      r.finish("failed", step_, msg);
    } catch (const WriteError& again) {
      fmt::print(stderr, "lbm_drum: summary.json could not be written either: {}\n", again.what());
    }
    return 4;
  }

  /// An unstable run: the message, the diagnostic snapshot vtk/unstable.vti and the summary; exit 3.
  int stop_unstable(long step, const std::string& msg) {
    Run& r = self();
    fmt::print(stderr, "lbm_drum: {}\n", msg);
    try {
      write_snapshot(step, "unstable.vti", false);
    } catch (const std::exception& e) {
      fmt::print(stderr, "lbm_drum: could not write the diagnostic snapshot: {}\n", e.what());
    }
    r.finish("unstable", step, msg);
    return 3;
  }

  int interrupt() {
    Run& r = self();
    const std::string msg =
        fmt::format("interrupted at step {} (t = {:.6g} s); continue with --restart {}", step_, step_ * u_.dt,
                    (opt_.out / "checkpoint" / fmt::format("step_{:010d}.h5", step_)).string());
    write_checkpoint();
    r.finish("interrupted", step_, msg);
    fmt::print(stderr, "\nlbm_drum: {}\n", msg);
    return 130;
  }

  /// Writes the checkpoint of this step: the format, the case identity and the grid, the run's own
  /// entries (checkpoint_entries), the loop's state, and the solver's state (serially its arrays
  /// into one file; on ranks a piece per rank under the root's manifest: run/stepper.hpp). Then keeps the newest
  /// run.checkpoints_kept, once the new one is safely written. Restored by load_checkpoint.
  void write_checkpoint() {
    Run& r = self();
    io::Checkpoint c;
    c.numbers["format_version"] = Run::kFormatVersion;
    const Grid& g = r.s_.grid();
    c.strings = {{"precision", r.precision()},   {"lattice", "D3Q19"},
                 {"scene", sc_.kind_name},       {"git_hash", LBM_GIT_HASH},
                 {"case", case_identity(case_)}, {"grid", fmt::format("{} {} {}", g.nx, g.ny, g.nz)}};
    r.checkpoint_entries(c);
    save_loop_state(c);
    const std::filesystem::path path = opt_.out / "checkpoint" / fmt::format("step_{:010d}.h5", step_);
    r.stepper_->write_state(opt_.out, path, c);
    prune_checkpoints(opt_.out / "checkpoint", std::size_t(case_.integer("run.checkpoints_kept")));
  }

  /// --restart: the checkpoint read and checked (format, lattice, precision, case), the solver's
  /// state (its visit_state()) and the loop's loaded, then the run's own numbers (restore_run). A
  /// checkpoint that cannot be read, or lacks what this build writes, is bad input (exit 2).
  template <class Solver>
  void load_checkpoint(const std::string& file, Solver& solver) {
    Run& r = self();
    try {
      const io::Checkpoint c = io::read_checkpoint(file);
      auto refuse = [&](const std::string& why) { throw CaseError(fmt::format("--restart {}: {}", file, why)); };
      check_checkpoint(c, file, Run::kFormatVersion, r.precision(), case_identity(case_));
      load_state(c, solver, refuse);
      load_loop_state(c);
      r.restore_run(c);
    } catch (const CaseError&) {
      throw;
    } catch (const std::exception& e) {
      throw CaseError(
          fmt::format("--restart {}: {}; accepted: a checkpoint this build wrote for this case "
                      "(OUT/checkpoint/step_*.h5)",
                      file, e.what()));
    }
  }

  /// The run's counters, its series and the drum's recent angles in a checkpoint, and back.
  void save_loop_state(io::Checkpoint& c) const {
    c.numbers["step"] = double(step_), c.numbers["outputs"] = double(outputs_),
    c.numbers["checkpoints"] = double(checkpoints_), c.numbers["time_s"] = step_ * u_.dt;
    std::vector<double> times;
    std::string names;
    for (const auto& [t, f] : series_) times.push_back(t), names += f + "\n";
    c.strings["series_files"] = names;
    c.f64["series_times"] = times, c.f64["recent_angles"] = recent_angles_;
  }
  void load_loop_state(const io::Checkpoint& c) {
    step_ = std::lround(c.number("step"));
    outputs_ = std::lround(c.number("outputs"));
    checkpoints_ = std::lround(c.number("checkpoints"));
    std::istringstream names(c.text("series_files"));
    std::string f;
    for (double t : c.doubles("series_times")) {
      std::getline(names, f);
      series_.emplace_back(t, f);
    }
    recent_angles_ = c.doubles("recent_angles");
  }

  /// The end of every output: the time-series row flushed (a full disk is a WriteError), the
  /// snapshot when output.vtk, and the progress line.
  void end_output(long step) {
    Run& r = self();
    ts_.flush();
    if (!ts_) throw WriteError("cannot write " + (opt_.out / "timeseries.csv").string() + ": " + std::strerror(errno));
    if (case_.flag("output.vtk"))
      write_snapshot(step, fmt::format("{}_{:06d}.vti", sc_.kind_name, series_.size()), true);
    if (step > 0) r.progress(step);
  }
  /// The snapshot vtk/`name` of this step; `series`: listed in the .pvd. On ranks a piece per rank
  /// and a .pvti where the model writes pieces, else the whole box's fields (whole_snapshot).
  void write_snapshot(long step, const std::string& name, bool series) {
    Run& r = self();
    if (series)
      if (const auto pvti = r.stepper_->snapshot_pieces(name, opt_.out / "vtk")) return add_to_series(step, *pvti);
    sync();
    io::write_vti((opt_.out / "vtk" / name).string(), snapshot_geometry(sc_), r.whole_snapshot());
    if (series) add_to_series(step, name);
  }
  /// A snapshot of the series: listed in the .pvd at its time.
  void add_to_series(long step, const std::string& name) {
    series_.emplace_back(step * u_.dt, "vtk/" + name);
    io::write_pvd((opt_.out / (sc_.kind_name + ".pvd")).string(), series_);
  }
  /// A progress line: rewritten in place on a terminal, one per line otherwise.
  void print_progress(const std::string& line, long step) const {
    if (isatty(fileno(stdout)))
      fmt::print("\r{}\033[K{}", line, step >= sc_.steps ? "\n" : "");
    else
      fmt::print("{}\n", line);
    std::fflush(stdout);
  }

  /// Steps in a quarter revolution of the drum, and outputs in it (at least 4).
  double quarter_revolution_steps() const { return 0.5 * std::numbers::pi / std::abs(sc_.omega()); }
  std::size_t quarter_revolution_outputs() const {
    return std::size_t(std::max(4.0, std::ceil(quarter_revolution_steps() / sc_.output_steps)));
  }
  /// Keeps the angles of the last quarter revolution (or of the last 8 outputs).
  void keep_recent_angles() {
    const std::size_t window = sc_.omega() != 0 ? quarter_revolution_outputs() : 8;
    while (recent_angles_.size() > window) recent_angles_.erase(recent_angles_.begin());
  }
  /// Steady: the angle of repose over the last quarter revolution (at least 4 outputs) swings by
  /// less than run.steady_tolerance_deg.
  bool steady() const {
    const std::size_t need = quarter_revolution_outputs();
    if (recent_angles_.size() < need || double(step_) < 2 * quarter_revolution_steps()) return false;
    const auto [mn, mx] = std::minmax_element(recent_angles_.end() - long(need), recent_angles_.end());
    return *mx - *mn < case_.real("run.steady_tolerance_deg");
  }
};

}  // namespace lbm::run
