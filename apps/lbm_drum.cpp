// lbm_drum: the rotating-drum simulator. Until the drum scene lands (see README), it runs the
// verification demo of the core solver: impulsive spin-up of a liquid-filled drum in SI units,
// compared with the exact Bessel series while it runs, with VTK snapshots, CSV and a summary.
#include <omp.h>
#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lbm/core/error.hpp"
#include "lbm/io/vti_writer.hpp"
#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/lattice_solver.hpp"
#include "lbm/units/unit_converter.hpp"
#include "lbm/verification/exact_solutions.hpp"

namespace fs = std::filesystem;
using namespace lbm;

namespace {

struct DemoCase {
  double radius = 0.1;    // m
  double omega = 0.3;     // rad/s, counter-clockwise seen from +z
  double nu = 1e-3;       // m2/s (a light oil)
  double rho = 1000.0;    // kg/m3
  double gravity = 9.81;  // m/s2, along -y
  int cells_across = 64;  // across the diameter
  double compressibility = 0.03;
  double end_time = 1.0;        // s (0.1 R^2/nu)
  double snapshot_every = 0.1;  // s
};

void write_text_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw Error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "null"; }

int run_demo(const DemoCase& dc, const fs::path& out, bool quiet, const std::string& command_line) {
  DiscretisationRequest req;
  req.length = 2 * dc.radius, req.cells = dc.cells_across, req.height = 2 * dc.radius, req.gravity = dc.gravity;
  req.u_max = dc.omega * dc.radius, req.rho0 = dc.rho, req.compressibility = dc.compressibility;
  req.nu_min = req.nu_max = dc.nu;
  const Discretisation disc = derive_discretisation(req);
  const UnitConverter& units = disc.units;

  const double R = units.length_to_lattice(dc.radius);
  SolverSetup setup;
  setup.grid = {dc.cells_across + 4, dc.cells_across + 4, 1};
  const Vec3 c(0.5 * (setup.grid.nx - 1), 0.5 * (setup.grid.ny - 1), 0.0);
  const double omega_lat = units.velocity_to_lattice(dc.omega * dc.radius) / R;
  setup.walls = {cylinder_inner_wall(c, R, rotating_about_z(c, omega_lat))};
  setup.kernel.ay = -disc.g_lat;
  setup.kernel.bounds = {disc.tau_min, disc.tau_max, 1e-12};
  LatticeSolver<double, TRT, Newtonian> s(setup, TRT{}, Newtonian{disc.nu_min_lat});
  // Hydrostatic start, c_s^2 drho/dy = -rho g: rho = exp(3 g_lat (y_c - y)), so the start sends no
  // pressure wave (the linearised profile leaves a slosh of a few % of this slow wall's speed).
  s.initialise([&](int, int y, int) { return Macro{std::exp(3.0 * disc.g_lat * (c.y() - y)), 0.0, 0.0, 0.0}; });

  const index_t fluid = s.flags().count(kFluid);
  if (!quiet) {
    fmt::print("lbm_drum {} ({}) | precision double | {} OpenMP threads\n", LBM_VERSION, LBM_GIT_HASH,
               omp_get_max_threads());
    fmt::print(
        "verification demo: impulsive spin-up of a liquid-filled drum (R = {} m, omega = {} rad/s, nu = {} m2/s)\n",
        dc.radius, dc.omega, dc.nu);
    fmt::print("{}", disc.table());
    fmt::print("cells {} x {} x {} = {}, fluid {}, memory {:.1f} MB\n", setup.grid.nx, setup.grid.ny, setup.grid.nz,
               setup.grid.size(), fluid, 2.0 * s.populations().bytes() / 1e6);
  }

  const exact::SpinUp ref{R, omega_lat, disc.nu_min_lat};
  fs::create_directories(out / "vtk");
  std::ofstream ts(out / "timeseries.csv");
  ts << "step,time_s,u_theta_rel_l2_error,mass_drift_rel,max_mach\n";
  std::vector<std::pair<double, std::string>> series;
  const double m0 = s.total_mass();
  const long total_steps = std::lround(units.time_to_lattice(dc.end_time));
  const long snapshots = std::max(1L, std::lround(dc.end_time / dc.snapshot_every));
  const long every = (total_steps + snapshots - 1) / snapshots;
  const auto t0 = std::chrono::steady_clock::now();
  double error = 0, drift = 0, mach_max = 0, compute_s = 0;

  auto snapshot = [&](long step) {
    const double t_si = step * units.dt;
    const Grid& g = s.grid();
    io::CellArray vel{"velocity", 3, {}}, p{"pressure", 1, {}}, flags{"flags", 1, {}}, ue{"u_theta_exact", 1, {}};
    double num = 0, den = 0, umax = 0;
    for (index_t n = 0; n < g.size(); ++n) {
      const auto [x, y, z] = g.coords(n);
      const bool f = s.flags().is_fluid(n);
      const Macro m = f ? s.macro(n) : Macro{1, 0, 0, 0};
      const double rx = x - c.x(), ry = y - c.y(), r = std::hypot(rx, ry);
      vel.values.insert(vel.values.end(), {float(units.velocity_to_si(m.ux)), float(units.velocity_to_si(m.uy)), 0.f});
      p.values.push_back(float(units.pressure_to_si((m.rho - 1.0) / 3.0)));
      flags.values.push_back(float(s.flags()[n]));
      const double uex = f ? ref.u_theta(r, double(step)) : 0.0;
      ue.values.push_back(float(units.velocity_to_si(uex)));
      if (f) {
        const double ut = (-ry * m.ux + rx * m.uy) / r;
        num += (ut - uex) * (ut - uex), den += uex * uex;
        umax = std::max(umax, std::hypot(m.ux, m.uy));
      }
    }
    error = den > 0 ? std::sqrt(num / den) : 0.0;
    drift = std::abs(s.total_mass() - m0) / m0;
    mach_max = std::max(mach_max, umax * std::sqrt(3.0));
    io::ImageGeometry geo{g.nx, g.ny, g.nz, units.dx, {-(c.x() + 0.5) * units.dx, -(c.y() + 0.5) * units.dx, 0.0}};
    const std::string name = fmt::format("spin_up_{:06d}.vti", series.size());
    io::write_vti((out / "vtk" / name).string(), geo, {vel, p, flags, ue});
    series.emplace_back(t_si, "vtk/" + name);
    io::write_pvd((out / "spin_up.pvd").string(), series);
    ts << fmt::format("{},{:.6g},{:.6e},{:.3e},{:.4f}\n", step, t_si, error, drift, umax * std::sqrt(3.0));
    ts.flush();
    if (!quiet)
      fmt::print(
          "step {:6d} | t {:.3f} s ({:.3f} R^2/nu) | u_theta error vs Bessel series {:.2e} | mass drift {:.1e} | max "
          "Ma {:.4f}\n",
          step, t_si, t_si * dc.nu / (dc.radius * dc.radius), error, drift, umax * std::sqrt(3.0));
  };

  snapshot(0);
  for (long step = 0; step < total_steps;) {
    const long n = std::min(every, total_steps - step);
    const auto c0 = std::chrono::steady_clock::now();
    s.run(n);
    compute_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    step += n;
    if (!s.all_finite()) {
      fmt::print(stderr, "lbm_drum: instability: non-finite populations at step {} (t = {:.4g} s)\n", step,
                 step * units.dt);
      return 3;
    }
    snapshot(step);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double mlups = double(setup.grid.size()) * total_steps / compute_s / 1e6;
  const double mflups = double(fluid) * total_steps / compute_s / 1e6;

  std::string profile = "r_m,u_theta_m_s,u_theta_exact_m_s\n";
  for (int x = int(c.x()) + 1; x < setup.grid.nx; ++x) {
    const int y = int(std::lround(c.y()));
    const index_t n = setup.grid.index(x, y, 0);
    if (!s.flags().is_fluid(n)) break;
    const double r = x - c.x();
    profile += fmt::format("{:.6e},{:.6e},{:.6e}\n", r * units.dx, units.velocity_to_si(s.macro(n).uy),
                           units.velocity_to_si(ref.u_theta(r, double(total_steps))));
  }
  write_text_atomic(out / "profile.csv", profile);
  write_text_atomic(out / "run_info.toml",
                    fmt::format("version = \"{}\"\ngit_hash = \"{}\"\nthreads = {}\ncommand_line = \"{}\"\n",
                                LBM_VERSION, LBM_GIT_HASH, omp_get_max_threads(), command_line));
  write_text_atomic(
      out / "summary.json",
      fmt::format(
          "{{\n  \"status\": \"ok\",\n  \"demo\": \"spin_up\",\n  \"steps\": {},\n  \"time_s\": {},\n  \"wall_s\": "
          "{},\n"
          "  \"cells\": {},\n  \"mlups\": {},\n  \"mflups\": {},\n  \"mass_drift_rel\": {},\n"
          "  \"u_theta_rel_l2_error\": {},\n  \"froude\": {},\n  \"regime\": null,\n  \"repose_angle_deg\": null,\n"
          "  \"flowing_layer_m\": null,\n  \"surface_velocity_max_m_s\": null,\n"
          "  \"lattice\": {{\"dx_m\": {}, \"dt_s\": {}, \"tau_min\": {}, \"tau_max\": {}, \"mach_max\": {}}}\n}}\n",
          total_steps, json_number(total_steps * units.dt), json_number(wall), setup.grid.size(), json_number(mlups),
          json_number(mflups), json_number(drift), json_number(error),
          json_number(dc.omega * dc.omega * dc.radius / dc.gravity), json_number(units.dx), json_number(units.dt),
          json_number(disc.tau_min), json_number(disc.tau_max), json_number(mach_max)));
  if (!quiet)
    fmt::print(
        "done: {} steps in {:.2f} s ({:.1f} MLUPS, {:.1f} MFLUPS); final error vs Bessel series {:.2e}; wrote {}\n",
        total_steps, wall, mlups, mflups, error, out.string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lbm_drum: lattice-Boltzmann simulator of dense granular flow in rotating drums"};
  std::string out = "out/default";
  int threads = 0;
  bool quiet = false, overwrite = false;
  app.add_option("--out", out, "output directory")->capture_default_str();
  app.add_option("--threads", threads, "OpenMP threads (0: OMP_NUM_THREADS or all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", quiet, "no progress output");
  app.add_flag("--overwrite", overwrite, "replace an existing output directory");
  app.footer(
      "Until the drum scene and its case files land, lbm_drum runs the verification demo of the core solver: the\n"
      "impulsive spin-up of a liquid-filled drum in SI units, checked against the exact Bessel series.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (threads > 0) omp_set_num_threads(threads);
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);

  const fs::path dir(out);
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    if (!overwrite) {
      fmt::print(stderr,
                 "lbm_drum: output directory {} exists and is not empty; nothing was written. Use --overwrite "
                 "to replace it, or --out to choose another.\n",
                 out);
      return 2;
    }
    fs::remove_all(dir);
  }
  try {
    return run_demo(DemoCase{}, dir, quiet, command_line);
  } catch (const Error& e) {
    fmt::print(stderr, "lbm_drum: {}\n", e.what());
    return 2;
  }
}
