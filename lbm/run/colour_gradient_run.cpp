#include "lbm/run/colour_gradient_run.hpp"

#include <omp.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <vector>

#include "lbm/diagnostics/drum_regime.hpp"
#include "lbm/diagnostics/figures.hpp"
#include "lbm/diagnostics/grain_phase_view.hpp"
#include "lbm/io/atomic_file.hpp"
#include "lbm/io/checkpoint.hpp"
#include "lbm/io/vti_writer.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/run/checkpoint_files.hpp"
#include "lbm/run/colour_gradient_model.hpp"
#include "lbm/run/machine.hpp"
#include "lbm/run/run_loop.hpp"
#include "lbm/run/scene_geometry.hpp"
#include "lbm/run/signals.hpp"
#include "lbm/run/stepper.hpp"
#include "lbm/run/summary_json.hpp"
#include "lbm/solver/colour_gradient_solver.hpp"

namespace fs = std::filesystem;

namespace lbm {

namespace {

using run::Clock;
using run::jnum;
using run::jopt;
using run::seconds_since;

/// The run of a colour-gradient drum (run/run_loop.hpp), its steps taken by run/stepper.hpp.
template <Real T>
class ColourGradientRun : public run::RunLoop<ColourGradientRun<T>> {
  using Base = run::RunLoop<ColourGradientRun<T>>;
  friend Base;
  using Base::checkpoints_, Base::compute_s_, Base::kCheckEvery, Base::outputs_, Base::series_, Base::step_,
      Base::steady_time_, Base::sync, Base::t0_, Base::case_, Base::sc_, Base::opt_, Base::u_, Base::ts_,
      Base::recent_angles_;

 public:
  using Model = run::ColourGradientModel<T>;

  ColourGradientRun(const Case& c, const Scene& sc, const RunOptions& o)
      : Base(c, sc, o), model_{sc}, s_(model_.solver()) {
    const Grid& g = s_.grid();
    s_.initialise(model_.initial());
    for (index_t n = 0; n < g.size(); ++n) fluid_cells_ += !s_.flags().is_wall(n);
    f_ = typename Model::Fields(std::size_t(g.size()));
    stepper_ = run::choose_stepper(model_, s_, f_, counts_);
    if (o.restart) this->load_checkpoint(*o.restart, s_);
  }
  using Base::run;

 private:
  static constexpr const char* kAmbient = "colour_gradient";
  static constexpr double kFormatVersion = 1;
  static constexpr double kMachStop = 1.0;
  static constexpr double kExcursionStop = 0.9;
  /// The grains' hydrostatic compression plus their Ma^2 (at least 1e-4), as the free-surface run's.
  double excursion_limit() const {
    return sc_.colour().heavy_compression + std::max(sc_.colour().heavy_mach * sc_.colour().heavy_mach, 1e-4);
  }
  std::string unsound() const { return run::unsound_reason(mach_max_, excursion_max_, excursion_limit(), "pressure"); }
  std::string series_header() const { return kHeader; }
  static constexpr const char* kHeader =
      "step,time_s,grain_mass_kg,fluid_mass_kg,grain_mass_drift_rel,fluid_mass_drift_rel,max_speed_m_s,max_mach,"
      "grain_cells_at_tau_min,grain_cells_at_tau_max,unyielded_grain_cells,repose_angle_deg,flowing_layer_m,"
      "surface_velocity_max_m_s,pressure_excursion\n";

  const char* precision() const { return sizeof(T) == 4 ? "float" : "double"; }
  double mass_si() const { return sc_.disc.units.rho0 * std::pow(u_.dx, 3); }
  std::size_t field_bytes() const { return s_.field_bytes() + f_.bytes(); }
  double drift() const { return std::max(std::abs(drift_[0]), std::abs(drift_[1])); }
  double mlups() const { return compute_s_ > 0 ? double(s_.grid().size()) * double(step_) / compute_s_ / 1e6 : 0.0; }
  double mflups() const { return compute_s_ > 0 ? double(fluid_cells_) * double(step_) / compute_s_ / 1e6 : 0.0; }
  Vec3 position(int x, int y, int z) const { return run::scene_position(sc_, x, y, z); }

  void print_start() const {
    const Grid& g = s_.grid();
    fmt::print(
        "stability limits (checked every {} steps): the run stops past Mach {} (|u| against the sound speed of the "
        "cell's own phase), past a pressure excursion |p / p_0 - 1| of {} and past a relative mass drift of either "
        "phase of {:.3g}; it is reported as not sound past Mach {} or an excursion of {:.4f} (the grains' "
        "hydrostatic compression + Ma^2)\n",
        kCheckEvery, kMachStop, kExcursionStop, sc_.mass_drift_max, kMachLimit, excursion_limit());
    fmt::print("cells {} x {} x {} = {}, fluid {}; {} steps, output every {} steps; fields {:.1f} MB\n", g.nx, g.ny,
               g.nz, g.size(), fluid_cells_, sc_.steps, sc_.output_every, field_bytes() / 1e6);
  }

  void print_done(double wall) const {
    fmt::print(
        "done: {} steps, {:.4g} s simulated in {:.1f} s wall ({:.2f} MLUPS, {:.2f} MFLUPS); mass drift grains "
        "{:.2e}, fluid {:.2e}; peak memory {:.1f} MB; wrote {}\n",
        step_, step_ * u_.dt, wall, mlups(), mflups(), drift_[0], drift_[1], run::peak_resident_bytes() / 1e6,
        opt_.out.string());
  }

  void record_initial_mass() {
    sync();
    m0_ = s_.masses();
  }

  /// Stability and each phase's mass: returns 3 (after the diagnostic snapshot and summary) or 0.
  int check(long step) {
    const run::ColourScan sc = stepper_->check(step_, masses_);
    for (int k = 0; k < 2; ++k) drift_[k] = masses_[k] / m0_[k] - 1;
    if (sc.finite)
      mach_max_ = std::max(mach_max_, sc.mach), last_mach_ = sc.mach,
      excursion_max_ = std::max(excursion_max_, sc.excursion), last_excursion_ = sc.excursion;
    std::string why;
    index_t where = -1;
    if (!sc.finite || !std::isfinite(drift())) {
      why = "non-finite values", where = sc.bad;
    } else if (sc.mach > kMachStop) {
      why = fmt::format("a speed of Mach {:.2f} against the local sound speed (the run stops past {})", sc.mach,
                        kMachStop);
      where = sc.fastest;
    } else if (sc.excursion > kExcursionStop) {
      why = fmt::format(
          "the pressure left the weakly compressible range: |p / p_0 - 1| = {:.4f} (the run stops past {}; a sound "
          "run stays below {:.4f})",
          sc.excursion, kExcursionStop, excursion_limit());
      where = sc.excursion_at;
    } else if (drift() > sc_.mass_drift_max) {
      why = fmt::format(
          "a relative mass drift of {:.3e} (grains) and {:.3e} (fluid) passed numerics.mass_drift_max = "
          "{:.3g}",
          drift_[0], drift_[1], sc_.mass_drift_max);
    }
    if (why.empty()) return 0;
    sync();  // on ranks: the cell named below and the diagnostic snapshot from the whole box
    std::string place;
    if (where >= 0) {
      const auto [x, y, z] = s_.grid().coords(where);
      const Vec3 p = position(x, y, z);
      const ColourCell c = s_.cell(x, y, z);
      place = fmt::format(
          " in cell ({}, {}, {}) at ({:.4g}, {:.4g}, {:.4g}) m, grain share {:.3g}, density {:.5g} kg/m3, u ({:.4g}, "
          "{:.4g}, {:.4g}) m/s",
          x, y, z, p.x(), p.y(), p.z(), 0.5 * (1 + s_.density().phi(c.rho_r, c.rho_b)),
          (c.rho_r + c.rho_b) * sc_.disc.units.rho0, u_.velocity_to_si(c.ux), u_.velocity_to_si(c.uy),
          u_.velocity_to_si(c.uz));
    }
    const std::string msg = fmt::format(
        "numerical instability at step {} (t = {:.5g} s, checked every {} steps): {}{}. Fix: a denser fluid "
        "(ambient.rho; a smaller density ratio) or a more viscous one (ambient.nu), a smaller dt (numerics.mach_max, "
        "numerics.compressibility), or more numerics.cells_across",
        step, step * u_.dt, kCheckEvery, why, place);
    return this->stop_unstable(step, msg);
  }

  void measure() {
    const GrainPhaseView<T> view(s_);
    drum_ = drum_surface(view, sc_.drum().centre, sc_.drum().radius, sc_.drum().omega);
    if (drum_) {
      recent_angles_.push_back((sc_.drum().omega >= 0 ? 1 : -1) * drum_->angle_deg);
      this->keep_recent_angles();
    }
    if (sc_.drum().omega != 0)
      regime_ = drum_regime(view, sc_.drum().centre, sc_.drum().radius, sc_.drum().omega, drum_, recent_angles_);
  }
  std::optional<double> angle() const {
    return drum_ ? std::optional<double>((sc_.drum().omega >= 0 ? 1 : -1) * drum_->angle_deg) : std::nullopt;
  }
  std::optional<double> layer() const {
    return drum_ && drum_->layer > 0 ? std::optional<double>(u_.dx * drum_->layer) : std::nullopt;
  }
  std::optional<double> surface_speed() const {
    return drum_ ? std::optional<double>(u_.velocity_to_si(drum_->surface_speed)) : std::nullopt;
  }

  void output(long step) {
    sync();
    measure();
    const GrainClips& cl = s_.grain_clips();
    auto col = [](const std::optional<double>& v) { return v ? fmt::format("{:.6e}", *v) : std::string(); };
    const double umax = s_.max_speed();
    ts_ << fmt::format("{},{:.6e},{:.12e},{:.12e},{:.3e},{:.3e},{:.6e},{:.5f},{},{},{},{},{},{},{:.4e}\n", step,
                       step * u_.dt, masses_[0] * mass_si(), masses_[1] * mass_si(), drift_[0], drift_[1],
                       u_.velocity_to_si(umax), last_mach_, cl.at_min, cl.at_max, cl.unyielded, col(angle()),
                       col(layer()), col(surface_speed()), last_excursion_);
    this->end_output(step);
  }

  void progress(long step) {
    if (opt_.quiet) return;
    const double wall = seconds_since(t0_), frac = double(step) / sc_.steps;
    std::string extra;
    if (const auto a = angle()) extra += fmt::format(" | angle {:.2f} deg", *a);
    if (regime_) extra += fmt::format(" | {}", regime_name(regime_->regime));
    const std::string line = fmt::format(
        "t {:.4g} s ({:.3f} rev) | step {}/{} | {:.2f} MLUPS | ETA {:.0f} s | Ma {:.4f} | mass drift grains {:.1e} "
        "fluid {:.1e}{}",
        step * u_.dt, step * std::abs(sc_.drum().omega) / (2 * std::numbers::pi), step, sc_.steps, mlups(),
        frac > 0 ? wall * (1 - frac) / frac : 0.0, mach_max_, drift_[0], drift_[1], extra);
    this->print_progress(line, step);
  }

  /// The whole box's snapshot fields (run/colour_gradient_model.hpp colour_snapshot_arrays).
  std::vector<io::CellArray> whole_snapshot() const {
    const Grid& g = s_.grid();
    return model_.snapshot_arrays(s_, f_, {0, 0, 0}, {g.nx, g.ny, g.nz});
  }

  /// The run's own numbers in a checkpoint (run/run_loop.hpp write_checkpoint; back in restore_run).
  void checkpoint_entries(io::Checkpoint& c) const {
    c.numbers.insert({{"mass0_grains", m0_[0]},
                      {"mass0_fluid", m0_[1]},
                      {"mach_max", mach_max_},
                      {"excursion_max", excursion_max_}});
    c.strings["model"] = "colour_gradient";
  }

  /// The run's own numbers of a checkpoint (run/run_loop.hpp load_checkpoint).
  void restore_run(const io::Checkpoint& c) {
    m0_ = {c.number("mass0_grains"), c.number("mass0_fluid")};
    mach_max_ = c.number("mach_max");
    excursion_max_ = c.number("excursion_max");
    masses_ = s_.masses();
    for (int k = 0; k < 2; ++k) drift_[k] = masses_[k] / m0_[k] - 1;
  }

  void finish(const std::string& status, long, const std::string& message) {
    sync();
    const Discretisation& d = sc_.disc;
    std::string json = run::summary_head({status, message, sc_.kind_name, step_, u_.dt, seconds_since(t0_),
                                          s_.grid().size(), mlups(), mflups(), drift(), sc_.froude, regime_});
    json += fmt::format("  \"repose_angle_deg\": {},\n  \"flowing_layer_m\": {},\n", jopt(angle()), jopt(layer()));
    json += fmt::format("  \"surface_velocity_max_m_s\": {},\n  \"drum_torque_N_m\": null,\n", jopt(surface_speed()));
    json += fmt::format("  \"steady_time_s\": {},\n  \"flux_balance\": {},\n", jopt(steady_time_),
                        drum_ && drum_->rigid_bed_flux > 0 ? jnum(drum_->layer_flux / drum_->rigid_bed_flux) : "null");
    json +=
        "  \"front_m\": null,\n  \"final_height_m\": null,\n  \"front_history\": null,\n  \"surface_velocity_m_s\": "
        "null,\n  \"depth_m\": null,\n";
    json += fmt::format("  \"field_bytes\": {},\n  \"peak_resident_bytes\": {},\n", field_bytes(),
                        run::peak_resident_bytes());
    json += "  \"stages_s\": null,\n";
    json += fmt::format(
        "  \"stability\": {{\"sound\": {}, \"unsound_because\": \"{}\", \"checked_every_steps\": {}, \"mach_limit\": "
        "{}, \"mach_stop\": {}, \"pressure_excursion_max\": {}, \"pressure_excursion_limit\": {}, "
        "\"pressure_excursion_stop\": {}, \"mass_drift_limit\": {}}},\n",
        unsound().empty() ? "true" : "false", unsound(), kCheckEvery, jnum(kMachLimit), jnum(kMachStop),
        jnum(excursion_max_), jnum(excursion_limit()), jnum(kExcursionStop), jnum(sc_.mass_drift_max));
    json += "  \"interface\": null,\n";
    const GrainClips& cl = s_.grain_clips();
    json += fmt::format(
        "  \"ambient\": {{\"model\": \"colour_gradient\", \"fluid_density_kg_m3\": {}, \"fluid_viscosity_m2_s\": {}, "
        "\"density_ratio\": {}, \"fluid_tau\": {}, \"grain_mach\": {}, \"grain_hydrostatic_compression\": {}, "
        "\"grain_mass_drift_rel\": {}, \"fluid_mass_drift_rel\": {}, \"grain_cells_at_tau_min\": {}, "
        "\"grain_cells_at_tau_max\": {}, \"unyielded_grain_cells\": {}, \"wall\": \"half_way\"}},\n",
        jnum(case_.real("ambient.rho")), jnum(case_.real("ambient.nu")), jnum(sc_.colour().density_ratio),
        jnum(tau_from_nu(sc_.colour().setup.nu_b)), jnum(sc_.colour().heavy_mach), jnum(sc_.colour().heavy_compression),
        jnum(drift_[0]), jnum(drift_[1]), cl.at_min, cl.at_max, cl.unyielded);
    json += run::summary_lattice(u_, d.tau_min, d.tau_max, mach_max_);
    write_file_atomic(opt_.out / "summary.json", json);
  }

  Model model_;
  ColourGradientSolver<T> s_;
  typename Model::Fields f_;  ///< the whole box's (on ranks: gathered at each sync)
  typename Model::Counts counts_;
  std::unique_ptr<run::Stepper<Model>> stepper_;
  std::optional<DrumSurface> drum_;
  std::optional<RegimeFigures> regime_;
  std::array<double, 2> m0_{1, 1}, masses_{0, 0}, drift_{0, 0};
  double mach_max_ = 0, last_mach_ = 0, excursion_max_ = 0, last_excursion_ = 0;
  index_t fluid_cells_ = 0;
};

template <Real T>
int run_precision(const Case& c, const Scene& sc, const RunOptions& o) {
  return run::run_model(run::ColourGradientModel<T>{sc}, o.restart, o.out,
                        [&] { return ColourGradientRun<T>(c, sc, o).run(); });
}

}  // namespace

int run_colour_gradient(const Case& c, const Scene& sc, const RunOptions& o) {
  return sc.single_precision ? run_precision<float>(c, sc, o) : run_precision<double>(c, sc, o);
}

}  // namespace lbm
