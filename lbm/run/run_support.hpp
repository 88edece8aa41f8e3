/// \brief What every run of a case shares, whatever its solver (run/runner.cpp for the free
/// surface, run/colour_gradient_run.cpp for two resolved fluids): the signal flag of SIGINT and
/// SIGTERM, the clock and memory figures, the checkpoint files of an output directory and the
/// solver state they hold, the case identity a restart must share, and the time series cut back
/// to a restart's step. Touches only files under the run's output directory.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "lbm/case/case.hpp"
#include "lbm/io/checkpoint.hpp"
#include "lbm/io/vti_writer.hpp"
#include "lbm/scene/drum_regime.hpp"
#include "lbm/scene/scene.hpp"

namespace lbm::run {

using Clock = std::chrono::steady_clock;

/// SIGINT and SIGTERM set a flag (the run finishes its step, writes a checkpoint, exits 130).
void install_signal_handlers();
bool interrupted();

double seconds_since(Clock::time_point t0);
/// A JSON number, or null when not finite (or absent).
std::string jnum(double v);
std::string jopt(const std::optional<double>& v);

/// Largest resident set of the process so far, and now (bytes; 0 if unknown).
std::size_t peak_resident_bytes();
std::size_t resident_bytes();

/// The case's values that a restart must share (the [run] and [output] keys may change).
std::string case_identity(const Case& c);

/// The checkpoints in `dir`, oldest first (their names sort by step).
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& dir);
/// Removes all but the newest `keep` of them (and the pieces of one written on ranks).
void prune_checkpoints(const std::filesystem::path& dir, std::size_t keep);
/// Writes the checkpoint of a serial run, and removes the pieces of a checkpoint of the same name
/// written on ranks (parallel/checkpoint.hpp) by an earlier run into the same directory.
void write_serial_checkpoint(const std::filesystem::path& path, const io::Checkpoint& c);
/// On a restart: `path` keeps its whole rows up to `step` (a full disk may have cut the last one short).
void keep_timeseries_up_to(const std::filesystem::path& path, long step, const std::string& header);

/// The SI position of cell (x, y, z), the snapshots' coordinates: from the drum's axis, or from
/// the back wall and floor of a box.
Vec3 scene_position(const Scene& sc, int x, int y, int z);

/// The walls' speed at `step` as a fraction of the scene's (the spin-up ramp; 1 without one).
inline double wall_speed(const Scene& sc, long step) {
  return sc.spin_up_steps > 0 ? std::min(1.0, double(step) / sc.spin_up_steps) : 1.0;
}
/// The walls once, for ParaView (SI, the snapshots' coordinates): the drum's cylinder (and end
/// walls), or the planes of a box.
io::SurfaceMesh wall_mesh(const Case& c, const Scene& sc);

/// Why a run was not sound ("" if it was): its largest Mach number past the lattice's limit, its
/// largest excursion (of the density, or of the pressure: `what`) past its budget.
std::string unsound_reason(double mach_max, double excursion_max, double excursion_limit, const char* what);

/// The first keys of summary.json, the same for every run: from "{" to "regime_figures" (null
/// where the run has no regime), each line ending in a comma.
struct SummaryHead {
  std::string status, message, scene;
  long steps = 0;
  double dt = 0, wall_s = 0;
  index_t cells = 0;
  double mlups = 0, mflups = 0, mass_drift = 0, froude = -1;  ///< froude < 0: none
  std::optional<RegimeFigures> regime;
};
std::string summary_head(const SummaryHead& h);
/// The last key of summary.json and the closing brace.
std::string summary_lattice(const UnitConverter& u, double tau_min, double tau_max, double mach_max);

/// Refuses (CaseError naming `file`) a checkpoint of another format, lattice, precision or case.
void check_checkpoint(const io::Checkpoint& c, const std::string& file, double format_version,
                      const std::string& precision, const std::string& identity);

/// Adds every array of a solver's visit_state() to `c`, written from the solver's own memory.
template <class Solver>
void add_state(io::Checkpoint& c, Solver& s) {
  s.visit_state([&](const char* name, auto* data, std::size_t n) {
    using V = std::remove_cv_t<std::remove_pointer_t<decltype(data)>>;
    io::Checkpoint::View v{name};
    v.n = n;
    if constexpr (std::is_same_v<V, double>)
      v.f64 = data;
    else if constexpr (std::is_same_v<V, float>)
      v.f32 = data;
    else
      v.u8 = data;
    c.views.push_back(v);
  });
}

/// Loads every array of a solver's visit_state() from `c`; refuse(why) for a missing or mis-sized one.
template <class Solver>
void load_state(const io::Checkpoint& c, Solver& s, const std::function<void(const std::string&)>& refuse) {
  s.visit_state([&](const char* name, auto* data, std::size_t n) {
    using V = std::remove_cv_t<std::remove_pointer_t<decltype(data)>>;
    auto load = [&](const auto& v) {
      if (v.size() != n)
        refuse(std::string("array ") + name + " has " + std::to_string(v.size()) + " values, expected " +
               std::to_string(n));
      std::copy(v.begin(), v.end(), data);
    };
    load(io::array_of<V>(c, name));
  });
}

}  // namespace lbm::run
