#include "lbm/run/run_support.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <fstream>
#include <numbers>
#include <sstream>

#include "lbm/io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace lbm::run {

namespace {
std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }
}  // namespace

void install_signal_handlers() {
  g_signal.store(0);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool interrupted() { return g_signal.load() != 0; }

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
std::string jnum(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "null"; }
std::string jopt(const std::optional<double>& v) { return v ? jnum(*v) : "null"; }

std::size_t peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::size_t(u.ru_maxrss) * 1024;
}

std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * std::size_t(sysconf(_SC_PAGESIZE));
}

std::string case_identity(const Case& c) {
  std::string id;
  std::istringstream in(c.resolved_toml());
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.rfind("[", 0) == 0) section = line;
    if (section == "[run]" || section == "[output]" || line.empty() || line[0] == '#' || line[0] == '[') continue;
    id += section + line.substr(0, line.find("  #")) + "\n";
  }
  return id;
}

std::vector<fs::path> list_checkpoints(const fs::path& dir) {
  std::vector<fs::path> all;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".h5") all.push_back(e.path());
  std::sort(all.begin(), all.end());
  return all;
}

void prune_checkpoints(const fs::path& dir, std::size_t keep) {
  const std::vector<fs::path> all = list_checkpoints(dir);
  for (std::size_t k = 0; k + keep < all.size(); ++k) {
    fs::remove(all[k]);
    std::error_code ec;
    fs::remove_all(io::pieces_directory(all[k]), ec);  // written on ranks: its pieces too
  }
}

void write_serial_checkpoint(const fs::path& path, const io::Checkpoint& c) {
  io::write_checkpoint(path.string(), c);
  std::error_code ec;
  fs::remove_all(io::pieces_directory(path), ec);  // of a run on ranks that wrote this step before
}

void keep_timeseries_up_to(const fs::path& path, long step, const std::string& header) {
  std::ifstream in(path);
  std::string text = header, line;
  std::getline(in, line);
  const auto columns = std::count(header.begin(), header.end(), ',');
  while (std::getline(in, line))
    if (std::count(line.begin(), line.end(), ',') == columns && std::stol(line.substr(0, line.find(','))) <= step)
      text += line + "\n";
  write_file_atomic(path, text);
}

Vec3 scene_position(const Scene& sc, int x, int y, int z) {
  const bool drum = sc.kind == SceneKind::kDrum;
  const double ox = drum ? sc.centre.x() : sc.back_wall_x - 0.5, oy = drum ? sc.centre.y() : sc.floor_y - 0.5;
  const double dx = sc.disc.units.dx;
  return Vec3((x - ox) * dx, (y - oy) * dx, z * dx);
}

io::SurfaceMesh wall_mesh(const Case& cs, const Scene& sc) {
  io::SurfaceMesh m;
  const Grid& g = sc.setup.grid;
  const double dx = sc.disc.units.dx;
  const Vec3 o = scene_position(sc, 0, 0, 0);
  auto at = [&](double x, double y, double z) {
    return std::array<double, 3>{o.x() + x * dx, o.y() + y * dx, o.z() + z * dx};
  };
  const bool end_walls = sc.kind == SceneKind::kDrum && cs.text("drum.axial") == "walls";
  const double z0 = end_walls ? 0.5 : -0.5, z1 = end_walls ? g.nz - 1.5 : g.nz - 0.5;
  auto quad = [&](std::array<double, 3> a, std::array<double, 3> b, std::array<double, 3> c, std::array<double, 3> d) {
    const int k = int(m.points.size());
    m.points.insert(m.points.end(), {a, b, c, d});
    m.quads.push_back({k, k + 1, k + 2, k + 3});
  };
  if (sc.kind == SceneKind::kDrum) {
    const int n = 128;
    const Vec3& c = sc.centre;
    for (int k = 0; k < n; ++k) {
      const double a0 = 2 * std::numbers::pi * k / n, a1 = 2 * std::numbers::pi * (k + 1) / n;
      const double x0 = c.x() + sc.radius * std::cos(a0), y0 = c.y() + sc.radius * std::sin(a0);
      const double x1 = c.x() + sc.radius * std::cos(a1), y1 = c.y() + sc.radius * std::sin(a1);
      quad(at(x0, y0, z0), at(x1, y1, z0), at(x1, y1, z1), at(x0, y0, z1));
      if (end_walls)
        for (double z : {z0, z1}) quad(at(c.x(), c.y(), z), at(x0, y0, z), at(x1, y1, z), at(c.x(), c.y(), z));
    }
    return m;
  }
  const double xa = 0.5, xb = g.nx - 1.5, ya = 0.5, yb = g.ny - 1.5;
  if (sc.kind == SceneKind::kIncline) {  // periodic along x: the base and the lid
    for (double y : {ya, yb}) quad(at(-0.5, y, z0), at(0.5, y, z0), at(0.5, y, z1), at(-0.5, y, z1));
    return m;
  }
  for (double y : {ya, yb}) quad(at(xa, y, z0), at(xb, y, z0), at(xb, y, z1), at(xa, y, z1));
  for (double x : {xa, xb}) quad(at(x, ya, z0), at(x, yb, z0), at(x, yb, z1), at(x, ya, z1));
  return m;
}

std::string unsound_reason(double mach_max, double excursion_max, double excursion_limit, const char* what) {
  std::string why;
  if (mach_max > kMachLimit)
    why += fmt::format("the largest Mach number {:.3f} passed the lattice's limit {}; ", mach_max, kMachLimit);
  if (excursion_max > excursion_limit)
    why += fmt::format("the largest {} excursion {:.4f} passed the budget {:.4f} (hydrostatic + Ma^2); ", what,
                       excursion_max, excursion_limit);
  if (!why.empty()) why.resize(why.size() - 2);
  return why;
}

std::string summary_head(const SummaryHead& h) {
  std::string json = "{\n";
  json += fmt::format("  \"status\": \"{}\",\n", h.status);
  if (!h.message.empty()) {
    std::string m;
    for (char ch : h.message) m += ch == '"' ? std::string("\\\"") : std::string(1, ch);
    json += fmt::format("  \"message\": \"{}\",\n", m);
  }
  json += fmt::format("  \"scene\": \"{}\",\n  \"steps\": {},\n  \"time_s\": {},\n  \"wall_s\": {},\n", h.scene,
                      h.steps, jnum(h.steps * h.dt), jnum(h.wall_s));
  json += fmt::format("  \"cells\": {},\n  \"mlups\": {},\n  \"mflups\": {},\n  \"mass_drift_rel\": {},\n", h.cells,
                      jnum(h.mlups), jnum(h.mflups), jnum(h.mass_drift));
  json += fmt::format("  \"froude\": {},\n", h.froude >= 0 ? jnum(h.froude) : "null");
  const auto& r = h.regime;
  json += fmt::format("  \"regime\": {},\n", r ? fmt::format("\"{}\"", regime_name(r->regime)) : "null");
  if (r)
    json += fmt::format(
        "  \"regime_figures\": {{\"carried\": {}, \"free_flight\": {}, \"wall_coverage\": {}, \"surface_shape\": {}, "
        "\"ring_speed_ratio\": {}, \"co_rotating\": {}}},\n",
        jnum(r->carried), jnum(r->free_flight), jnum(r->coverage), jnum(r->shape), jnum(r->ring_speed_ratio),
        jnum(r->co_rotating));
  else
    json += "  \"regime_figures\": null,\n";
  return json;
}

std::string summary_lattice(const UnitConverter& u, double tau_min, double tau_max, double mach_max) {
  return fmt::format(
      "  \"lattice\": {{\"dx_m\": {}, \"dt_s\": {}, \"tau_min\": {}, \"tau_max\": {}, \"mach_max\": {}}}\n}}\n",
      jnum(u.dx), jnum(u.dt), jnum(tau_min), jnum(tau_max), jnum(mach_max));
}

void check_checkpoint(const io::Checkpoint& c, const std::string& file, double format_version,
                      const std::string& precision, const std::string& identity) {
  auto refuse = [&](const std::string& why) { throw CaseError(fmt::format("--restart {}: {}", file, why)); };
  if (c.number("format_version") != format_version)
    refuse(
        fmt::format("checkpoint format {} but this build reads format {}", c.number("format_version"), format_version));
  if (c.text("lattice") != "D3Q19") refuse("lattice " + c.text("lattice") + ", this build is D3Q19");
  if (c.text("precision") != precision)
    refuse(fmt::format("written in {} precision; this case runs in {} (numerics.precision)", c.text("precision"),
                       precision));
  if (c.text("case") != identity) {
    std::istringstream a(c.text("case")), b(identity);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb))
      if (la != lb) break;
    refuse(
        fmt::format("the checkpoint is of a different case: it has '{}' where this case has '{}' (only [run] "
                    "and [output] keys may change on a restart)",
                    la, lb));
  }
}

}  // namespace lbm::run
