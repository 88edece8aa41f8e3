// lbm_bench: this machine's memory bandwidth (a STREAM-style triad) and the throughput of each
// kernel variant on a periodic box, measured in one run (docs/performance.md).
//
//   lbm_bench [--json FILE] [--size N] [--threads N] [--precision float|double|both] [--model NAME]
//
// Models: memory (the in-place AA access pattern with no collision: the memory ceiling of trt and
// trt_mu_i), trt and trt_mu_i (the single-phase kernels), drum and drum_ref (the free-surface drum of
// the default case, optimised and reference kernel), colour_gradient (the two-phase model);
// drum_mpi (the drum with end walls on the MPI ranks lbm_bench runs on: mpirun -np N lbm_bench
// --model drum_mpi; docs/scaling.md), run alone.
//
// MLUPS counts every cell of the box; bytes_per_cell is the minimum memory traffic of one cell update
// of that variant (the STREAM convention: what the kernel must read and write, no write-allocate), and
// roofline_fraction = MLUPS x bytes_per_cell / triad bandwidth; of_memory = MLUPS / the memory-only
// kernel's on the same box (the in-place kernels' memory ceiling, which the triad, with its
// write-allocate, is not). --in-cache repeats memory, trt and trt_mu_i on a 192 x 8 x 8 box that
// the L2 caches hold: the compute ceiling beside the memory one. Each figure is the best of --repeat
// timed repetitions after a warm-up. Benchmarks, not tests: nothing here asserts a speed.
#include <omp.h>

#include <fmt/format.h>
// GCC 12 reports a false -Wrestrict inside CLI11's usage formatter (std::string's operator+ inlined
// from CLI/Formatter.hpp); it is not our code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wrestrict"
#include <CLI/CLI.hpp>
#pragma GCC diagnostic pop
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "lbm/case/case.hpp"
#include "lbm/core/aligned_buffer.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/io/atomic_file.hpp"
#include "lbm/lattice/d3q19.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/parallel/distributed.hpp"
#include "lbm/rheology/mu_i.hpp"
#include "lbm/rheology/newtonian.hpp"
#include "lbm/run/free_surface_model.hpp"
#include "lbm/scene/scene.hpp"
#include "lbm/solver/colour_gradient_solver.hpp"
#include "lbm/solver/lattice_solver.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// STREAM triad a = b + s c over three arrays of `mib` MiB each (first-touch by the same threads),
/// GB/s counted as 3 x 8 bytes per element (no write-allocate), best of `repeat`.
double stream_triad(std::size_t mib, int repeat) {
  const std::size_t n = mib * (std::size_t(1) << 20) / sizeof(double);
  lbm::AlignedBuffer<double> a(n), b(n), c(n);
  double* pa = a.data();
  double* pb = b.data();
  double* pc = c.data();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) pa[i] = 0.0, pb[i] = 1.0, pc[i] = 2.0;
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r <= repeat; ++r) {
    const auto t0 = Clock::now();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) pa[i] = pb[i] + 3.0 * pc[i];
    const double t = seconds_since(t0);
    if (r > 0) best = std::min(best, t);  // the first pass warms up
  }
  if (pa[n / 2] != 7.0) std::fprintf(stderr, "lbm_bench: triad check failed\n");
  return 3.0 * double(n) * sizeof(double) / best / 1e9;
}

struct Result {
  std::string name, precision;
  long cells = 0;
  double mlups = 0;        ///< box cells updated per second / 1e6
  double mflups = 0;       ///< liquid (collided) cells per second / 1e6
  double step_s = 0;       ///< wall time per step
  int bytes_per_cell = 0;  ///< model traffic per collided cell
  double roofline = 0;     ///< mflups x bytes_per_cell / triad
  double budget = -1;      ///< drum: step time / (single-phase step time x (fill + 0.2))
  double of_memory = -1;   ///< MLUPS / the memory-only kernel's on the same box and precision
  bool in_cache = false;   ///< on the small box of --in-cache
};

/// Best time of `repeat` repetitions of `steps` steps, after two warm-up steps.
template <class Solver>
double best_time(Solver& solver, long steps, int repeat) {
  solver.run(2);
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    solver.run(steps);
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

/// Enough steps for about 0.3 s per repetition at ~50 MLUPS.
long steps_for(long cells) { return std::clamp(15'000'000L / cells, 2L, 2000L); }

/// The AA pattern's memory traffic without the collision (the practical ceiling of the in-place
/// kernels on this machine): the even step swaps each cell's slots i and opposite(i); the odd step
/// swaps slot opposite(i) of x - c_i with slot i of x + c_i (the 19 addresses a cell reads and
/// writes in the odd step of collision/stream_collide_fast.hpp), for each pair (i, opposite(i)).
/// Each cell's flag byte is read and selects, as the kernels skip walls. Periodic box.
template <class T>
class MemoryOnlyAA {
 public:
  explicit MemoryOnlyAA(const lbm::Grid& g) : g_(g), f_(g), flags_(std::size_t(g.size()), 1) {
#pragma omp parallel for schedule(static)
    for (int z = 0; z < g.nz; ++z)
      for (int i = 0; i < L::Q; ++i)
        for (index_t n = g.index(0, 0, z); n < g.index(0, 0, z) + index_t(g.nx) * g.ny; ++n)
          f_(n, i) = T(1e-3 * (i + 1));
  }
  /// Two steps stream every population by its own velocity twice, as the AA kernels do without a
  /// collision: from a pattern unique to each cell and direction, S(x + 2 c_i, i) ends as S(x, i)
  /// began. False if any slot does not.
  bool streams() {
    const lbm::Grid& g = g_;
    auto tag = [](index_t n, int i) { return T(double(n % 4096) * 19 + i); };
    for (index_t n = 0; n < g.size(); ++n)
      for (int i = 0; i < L::Q; ++i) f_(n, i) = tag(n, i);
    even_ = true;
    run(2);
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y)
        for (int x = 0; x < g.nx; ++x)
          for (int i = 0; i < L::Q; ++i) {
            const auto& c = L::c[i];
            const index_t to = g.neighbour(x, y, z, 2 * c[0], 2 * c[1], 2 * c[2]);
            if (f_(to, i) != tag(g.index(x, y, z), i)) return false;
          }
    return true;
  }
  void run(long steps) {
    for (long s = 0; s < steps; ++s) {
      if (even_)
        even();
      else
        odd();
      even_ = !even_;
    }
  }

 private:
  using L = lbm::D3Q19;
  using index_t = lbm::index_t;

  // even() and odd() stay two loops: one step(bool) with a zero shift in the even step ran the
  // float ceiling 7 % slower in turns (311-328 against 341-348 MLUPS on 200 x 200 x 40; in double
  // no difference), and a ceiling must be the access pattern's fastest form.
  void even() {
    const lbm::Grid& g = g_;
    const std::uint8_t* fl = flags_.data();
#pragma omp parallel for collapse(2) schedule(static)
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y) {
        const index_t r = g.index(0, y, z);
        T* p0 = f_.dir(0) + r;
        for (int x = 0; x < g.nx; ++x) p0[x] = fl[r + x] ? p0[x] + T(0) : p0[x];
        for (int i = 1; i < L::Q; i += 2) {
          T* a = f_.dir(i) + r;
          T* b = f_.dir(i + 1) + r;
#pragma GCC ivdep
          for (int x = 0; x < g.nx; ++x) {
            const T va = a[x], vb = b[x];
            const bool live = fl[r + x] != 0;
            a[x] = live ? vb : va, b[x] = live ? va : vb;
          }
        }
      }
  }

  void odd() {
    const lbm::Grid& g = g_;
    const std::uint8_t* fl = flags_.data();
#pragma omp parallel for collapse(2) schedule(static)
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y) {
        const index_t r = g.index(0, y, z);
        T* p0 = f_.dir(0) + r;
        for (int x = 0; x < g.nx; ++x) p0[x] = fl[r + x] ? p0[x] + T(0) : p0[x];
        for (int i = 1; i < L::Q; i += 2) {
          const int cx = L::c[i][0], cy = L::c[i][1], cz = L::c[i][2];
          // Row starts of x - c_i and x + c_i (periodic in y and z).
          const index_t back = g.neighbour(0, y, z, 0, -cy, -cz), fwd = g.neighbour(0, y, z, 0, cy, cz);
          T* a = f_.dir(i + 1) + back;  // slot opposite(i) of x - c_i
          T* b = f_.dir(i) + fwd;       // slot i of x + c_i
          auto swap_at = [&](int x, int xa, int xb) {
            const T va = a[xa], vb = b[xb];
            const bool live = fl[r + x] != 0;
            a[xa] = live ? vb : va, b[xb] = live ? va : vb;
          };
          swap_at(0, (g.nx - cx) % g.nx, (g.nx + cx) % g.nx);
#pragma GCC ivdep  // a and b are different directions' slots
          for (int x = 1; x < g.nx - 1; ++x) {
            const T va = a[x - cx], vb = b[x + cx];
            const bool live = fl[r + x] != 0;
            a[x - cx] = live ? vb : va, b[x + cx] = live ? va : vb;
          }
          swap_at(g.nx - 1, (g.nx - 1 - cx + g.nx) % g.nx, (g.nx - 1 + cx) % g.nx);
        }
      }
  }

  lbm::Grid g_;
  lbm::PdfField<T> f_;
  std::vector<std::uint8_t> flags_;
  bool even_ = true;
};

/// The memory-only AA kernel on a periodic box (MemoryOnlyAA).
template <class T>
Result bench_memory(int nx, int ny, int nz, int repeat) {
  MemoryOnlyAA<T> k(lbm::Grid{nx, ny, nz});
  if (!k.streams()) {
    fmt::print(stderr, "lbm_bench: the memory-only kernel does not stream as the AA pattern does\n");
    std::exit(1);
  }
  const long cells = long(nx) * ny * nz, steps = steps_for(cells);
  const double best = best_time(k, steps, repeat);
  Result res;
  res.name = "memory";
  res.precision = sizeof(T) == 8 ? "double" : "float";
  res.cells = cells;
  res.step_s = best / double(steps);
  res.mlups = res.mflups = double(cells) / res.step_s / 1e6;
  res.bytes_per_cell = 2 * 19 * int(sizeof(T)) + 1;
  return res;
}

/// A periodic box of nx x ny x nz cells with a small random flow (LatticeSolver: in-place AA
/// streaming, every cell collided).
template <class T, class Rheology>
Result bench_kernel(const std::string& name, Rheology rheology, int nx, int ny, int nz, int repeat, int bytes_extra) {
  lbm::SolverSetup s;
  s.grid = {nx, ny, nz};
  s.kernel.bounds = {0.52, 1000.0, 1e-8};
  s.kernel.ay = -1e-5;
  lbm::LatticeSolver<T, lbm::TRT, Rheology> solver(s, lbm::TRT{}, rheology);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  solver.initialise([&](int, int, int) { return lbm::Macro{1.0 + 0.1 * u(rng), u(rng), u(rng), u(rng)}; });
  const long cells = long(nx) * ny * nz, steps = steps_for(cells);
  const double best = best_time(solver, steps, repeat);
  Result res;
  res.name = name;
  res.precision = sizeof(T) == 8 ? "double" : "float";
  res.cells = cells;
  res.step_s = best / double(steps);
  res.mlups = res.mflups = double(cells) / res.step_s / 1e6;
  // In-place (AA) streaming: 19 populations read and written back in place, one flag byte read.
  res.bytes_per_cell = 2 * 19 * int(sizeof(T)) + 1 + bytes_extra;
  return res;
}

/// The full drum step of lbm_drum (the embedded default case: fill 0.3, rolling, mu(I), moving
/// interpolated wall, free surface) with nx - 4 cells across and nz cells axially (periodic).
template <class T, lbm::Kernel K = lbm::Kernel::kFast>
Result bench_drum(int nx, int nz, int repeat) {
  constexpr bool reference = K == lbm::Kernel::kReference;
  const double across = nx - 4, dx = 0.2 / across;
  const lbm::Case c = lbm::Case::load(
      std::nullopt, {fmt::format("numerics.cells_across={}", int(across)), fmt::format("drum.length={:.17g}", nz * dx),
                     std::string("numerics.precision=") + (sizeof(T) == 8 ? "double" : "float")});
  lbm::Scene sc = lbm::build_scene(c);
  lbm::FreeSurfaceSolver<T, lbm::TRT, lbm::MuI, K> solver(sc.setup, lbm::TRT{}, std::get<lbm::MuI>(sc.law));
  solver.initialise(sc.initial);
  const lbm::Grid& g = sc.setup.grid;
  const long cells = long(g.size()), steps = steps_for(cells);
  const double best = best_time(solver, steps, repeat);
  Result res;
  res.name = reference ? "drum_ref" : "drum";
  res.precision = sizeof(T) == 8 ? "double" : "float";
  res.cells = cells;
  res.step_s = best / double(steps);
  res.mlups = double(cells) / res.step_s / 1e6;
  res.mflups = double(solver.flags().count(lbm::kLiquid)) / res.step_s / 1e6;
  // Per liquid cell: the populations (in place: read and written back; the reference's two
  // lattices: A read, B written and write-allocated) and the flag.
  res.bytes_per_cell = (reference ? 3 : 2) * 19 * int(sizeof(T)) + 1;
  return res;
}

/// The colour-gradient model (solver/colour_gradient_solver.hpp, the reference form) on a periodic
/// box holding an R droplet of a quarter of the box across in B, with interfacial tension; R is
/// `ratio` times denser than B (1: the density-matched model, without the stress correction).
template <class T>
Result bench_colour_gradient(int nx, int ny, int nz, int repeat, double ratio) {
  lbm::ColourGradientSetup s;
  s.grid = {nx, ny, nz};
  s.sigma = 1e-3;
  s.nu_b = 0.1, s.nu_r = 0.01;
  s.rho_r = ratio;
  lbm::ColourGradientSolver<T> solver(s);
  const double cx = nx / 2.0, cy = ny / 2.0, cz = nz / 2.0, r0 = std::min({nx, ny, nz}) / 4.0;
  solver.initialise([&](int x, int y, int z) {
    const double r = std::sqrt((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz));
    const double phi = -std::tanh((r - r0) / 2.0);
    return lbm::ColourCell{ratio * (1 + phi) / 2, (1 - phi) / 2, 0, 0, 0};
  });
  const long cells = long(nx) * ny * nz, steps = std::max(2L, steps_for(cells) / 8);
  const double best = best_time(solver, steps, repeat);
  Result res;
  res.name = ratio == 1 ? "colour_gradient" : "cg_ratio10";
  res.precision = sizeof(T) == 8 ? "double" : "float";
  res.cells = cells;
  res.step_s = best / double(steps);
  res.mlups = res.mflups = double(cells) / res.step_s / 1e6;
  // Two colour sets, each read and written by the collision (in place) and by the pull stream
  // (read A, write B); the flag; phi, grad phi, n and u written once and read once each.
  // With a density ratio, also rho_R and rho_B (written and read) and their gradients (six).
  res.bytes_per_cell = 4 * 2 * 19 * int(sizeof(T)) + 1 + 2 * 10 * int(sizeof(T)) +
                       (ratio == 1 ? 0 : 2 * 8 * int(sizeof(T))) + (sizeof(T) == 4 ? 4 * 4 : 0);
  return res;
}

/// The free-surface drum with end walls (fill 0.3, rolling, mu(I)), nx - 4 cells across and nz
/// axially, on the MPI ranks lbm_bench was started on (one without mpirun): the step, the halo
/// exchange, the bytes each rank sends per step, the cells each rank computes against those it
/// owns (docs/scaling.md). Printed by the root; the figures of the slowest rank.
template <class T>
int bench_distributed(int nx, int nz, int steps, const std::string& json) {
  namespace par = lbm::parallel;
  const par::Communicator& comm = par::Session::world();
  const double across = nx - 4, dx = 0.2 / across;
  const lbm::Case c =
      lbm::Case::load(std::nullopt, {fmt::format("numerics.cells_across={}", int(across)),
                                     fmt::format("drum.length={:.17g}", nz * dx), "drum.axial=\"walls\"",
                                     std::string("numerics.precision=") + (sizeof(T) == 8 ? "double" : "float")});
  const lbm::Scene sc = lbm::build_scene(c);
  const par::Block b = lbm::run::rank_block(sc, comm);
  par::Distributed<lbm::FreeSurfaceSolver<T, lbm::TRT, lbm::MuI, lbm::Kernel::kFast, lbm::Layout::kTwoLattice>> d(
      sc.setup, b, comm, lbm::TRT{}, std::get<lbm::MuI>(sc.law));
  d.initialise(sc.initial);
  d.run(std::max(1, steps / 10));  // warm-up
  comm.barrier();
  const double e0 = d.exchange_seconds(), r0 = d.rows_seconds(), m0 = d.halo().transfer_seconds();
  const std::size_t bytes0 = comm.bytes_sent();
  const auto t0 = Clock::now();
  d.run(steps);
  comm.barrier();
  const double wall = seconds_since(t0), exch = comm.max(d.exchange_seconds() - e0),
               exch_min = comm.min(d.exchange_seconds() - e0), rows = comm.max(d.rows_seconds() - r0),
               messages = comm.max(d.halo().transfer_seconds() - m0),
               messages_min = comm.min(d.halo().transfer_seconds() - m0);
  const double sent = comm.max(double(comm.bytes_sent() - bytes0) / steps);
  const double owned = double(b.owned_n[0]) * b.owned_n[1] * b.owned_n[2];
  const double box = double(d.solver().grid().size());
  const double redundancy = comm.max(box / owned);
  const lbm::Grid& g = sc.setup.grid;
  if (comm.root()) {
    const double mlups = double(g.size()) * steps / wall / 1e6;
    fmt::print(
        "drum_mpi {}: {} x {} x {} cells, {} ranks cut {} x {} (y x z), halo {}, {} OpenMP threads per rank: {:.3f} "
        "ms/step, {:.2f} MLUPS; exchange {:.1f} % of the step (the rank that waits most; {:.1f} % the one that waits "
        "least; of it the active rows' rebuild {:.1f} %, the messages {:.1f} % ({:.1f} % the least: the rest is the "
        "neighbour's lag), packing and unpacking the rest); {:.3f} MB sent per rank per step; "
        "box / owned cells {:.3f} (slowest rank)\n",
        sizeof(T) == 8 ? "double" : "float", g.nx, g.ny, g.nz, comm.size(), b.dims[1], b.dims[2], b.width,
        omp_get_max_threads(), 1e3 * wall / steps, mlups, 100 * exch / wall, 100 * exch_min / wall, 100 * rows / wall,
        100 * messages / wall, 100 * messages_min / wall, sent / 1e6, redundancy);
    if (!json.empty())
      lbm::write_file_atomic(
          json, fmt::format("{{\"model\": \"drum_mpi\", \"precision\": \"{}\", \"cells\": {}, \"ranks\": {}, "
                            "\"dims\": [1, {}, {}], \"halo\": {}, \"threads\": {}, \"step_s\": {:.6g}, "
                            "\"mlups\": {:.4f}, \"exchange_fraction\": {:.4f}, \"message_fraction\": {:.4f}, "
                            "\"message_fraction_min\": {:.4f}, \"bytes_per_rank_step\": {:.0f}, "
                            "\"box_over_owned\": {:.4f}}}\n",
                            sizeof(T) == 8 ? "double" : "float", g.size(), comm.size(), b.dims[1], b.dims[2], b.width,
                            omp_get_max_threads(), wall / steps, mlups, exch / wall, messages / wall,
                            messages_min / wall, sent, redundancy));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  lbm::parallel::Session mpi;
  CLI::App app{"lbm_bench: memory bandwidth and kernel throughput in one run"};
  std::string json, precision = "both", model = "all";
  int size = 96, length = 0, threads = 0, repeat = 5;
  bool in_cache = false;
  std::size_t triad_mib = 512;
  app.add_option("--json", json, "write the results as JSON to this file");
  app.add_option("--size", size, "edge of the periodic box, cells")->check(CLI::Range(8, 1024))->capture_default_str();
  app.add_option("--length", length, "cells along z (0: --size); the drum's axial length")->check(CLI::Range(0, 1024));
  app.add_option("--threads", threads, "OpenMP threads (0: OMP_NUM_THREADS or all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--precision", precision, "float, double or both")
      ->check(CLI::IsMember({"float", "double", "both"}))
      ->capture_default_str();
  app.add_flag("--in-cache", in_cache,
               "also run memory, trt and trt_mu_i on a 192 x 8 x 8 box held in the caches (the compute ceiling)");
  app.add_option("--model", model,
                 "memory (the AA access pattern without the collision), trt, trt_mu_i, drum, drum_ref (the drum with "
                 "the reference kernel), colour_gradient, "
                 "cg_ratio10 (the colour gradient at density ratio 10), all, or drum_mpi (the drum with end walls "
                 "on the MPI ranks lbm_bench runs on, alone)")
      ->check(CLI::IsMember(
          {"memory", "trt", "trt_mu_i", "drum", "drum_ref", "colour_gradient", "cg_ratio10", "all", "drum_mpi"}))
      ->capture_default_str();
  app.add_option("--repeat", repeat, "timed repetitions (the best counts)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--triad-mib", triad_mib, "MiB per triad array (far above the caches)")
      ->check(CLI::Range(1, 8192))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (threads > 0) omp_set_num_threads(threads);
  threads = omp_get_max_threads();
  if (model == "drum_mpi") {
    if (length == 0) length = size;
    const int steps = std::max(20, int(2e7 / (double(size) * size * length)));
    return precision == "float" ? bench_distributed<float>(size, length, steps, json)
                                : bench_distributed<double>(size, length, steps, json);
  }

  const double triad = stream_triad(triad_mib, repeat);
  fmt::print("lbm_bench: {} threads, STREAM triad {:.1f} GB/s (3 x {} MiB, best of {})\n", threads, triad, triad_mib,
             repeat);
  std::vector<Result> results;
  lbm::MuI mu;
  mu.d = 0.35, mu.rho_p = 1 / 0.6;
  const lbm::Newtonian newtonian{lbm::nu_from_tau(0.8)};
  if (length == 0) length = size;
  for (const char* p : {"double", "float"}) {
    if (precision != "both" && precision != p) continue;
    const bool dbl = std::string(p) == "double";
    if (model == "all" || model == "memory" || model == "trt" || model == "trt_mu_i")
      results.push_back(dbl ? bench_memory<double>(size, size, length, repeat)
                            : bench_memory<float>(size, size, length, repeat));
    if (model == "all" || model == "trt")
      results.push_back(dbl ? bench_kernel<double>("trt", newtonian, size, size, length, repeat, 0)
                            : bench_kernel<float>("trt", newtonian, size, size, length, repeat, 0));
    if (model == "all" || model == "trt_mu_i" || model == "drum" || model == "drum_ref")
      results.push_back(dbl ? bench_kernel<double>("trt_mu_i", mu, size, size, length, repeat, 0)
                            : bench_kernel<float>("trt_mu_i", mu, size, size, length, repeat, 0));
    if (model == "all" || model == "drum" || model == "drum_ref") {
      // The drum's budget: the single-phase mu(I) kernel's step on the same box x (fill + 0.2).
      const double single = results.back().step_s;
      for (bool ref : {false, true}) {
        if (ref != (model == "drum_ref") && model != "all") continue;
        constexpr auto kRef = lbm::Kernel::kReference;
        Result d =
            ref ? (dbl ? bench_drum<double, kRef>(size, length, repeat) : bench_drum<float, kRef>(size, length, repeat))
                : (dbl ? bench_drum<double>(size, length, repeat) : bench_drum<float>(size, length, repeat));
        d.budget = d.step_s / (single * (0.3 + 0.2));
        results.push_back(d);
      }
    }
    if (model == "all" || model == "colour_gradient")
      results.push_back(dbl ? bench_colour_gradient<double>(size, size, length, repeat, 1.0)
                            : bench_colour_gradient<float>(size, size, length, repeat, 1.0));
    if (model == "all" || model == "cg_ratio10")
      results.push_back(dbl ? bench_colour_gradient<double>(size, size, length, repeat, 10.0)
                            : bench_colour_gradient<float>(size, size, length, repeat, 10.0));
    if (in_cache) {
      // 192 x 8 x 8 x 19 x 8 B = 1.8 MB in double: both cores' L2; rows as long as the big box's,
      // so that the run ends and the per-step overhead weigh as little.
      constexpr int kX = 192, kYZ = 8;
      std::vector<Result> small = {
          dbl ? bench_memory<double>(kX, kYZ, kYZ, repeat) : bench_memory<float>(kX, kYZ, kYZ, repeat),
          dbl ? bench_kernel<double>("trt", newtonian, kX, kYZ, kYZ, repeat, 0)
              : bench_kernel<float>("trt", newtonian, kX, kYZ, kYZ, repeat, 0),
          dbl ? bench_kernel<double>("trt_mu_i", mu, kX, kYZ, kYZ, repeat, 0)
              : bench_kernel<float>("trt_mu_i", mu, kX, kYZ, kYZ, repeat, 0)};
      for (Result& r : small) r.in_cache = true, results.push_back(r);
    }
  }
  // Each kernel of the single-phase box against the memory-only kernel on the same box.
  for (Result& r : results)
    for (const Result& m : results)
      if (m.name == "memory" && r.name.rfind("trt", 0) == 0 && m.precision == r.precision && m.cells == r.cells)
        r.of_memory = r.mlups / m.mlups;
  fmt::print("{:<17} {:<7} {:>9} {:>8} {:>8} {:>10} {:>7} {:>7} {:>9} {:>9} {:>7}\n", "kernel", "prec", "cells",
             "MLUPS", "MFLUPS", "ms/step", "B/cell", "GB/s", "roofline", "of_memory", "budget");
  for (Result& r : results) {
    r.roofline = r.mflups * 1e6 * r.bytes_per_cell / (triad * 1e9);
    fmt::print("{:<17} {:<7} {:>9} {:>8.1f} {:>8.1f} {:>10.3f} {:>7} {:>7.1f} {:>9.2f} {:>9} {:>7}\n",
               r.in_cache ? r.name + " (cache)" : r.name, r.precision, r.cells, r.mlups, r.mflups, 1e3 * r.step_s,
               r.bytes_per_cell, r.mflups * r.bytes_per_cell / 1e3, r.roofline,
               r.of_memory >= 0 ? fmt::format("{:.2f}", r.of_memory) : "-",
               r.budget >= 0 ? fmt::format("{:.2f}", r.budget) : "-");
  }
  if (!json.empty()) {
    std::string s = fmt::format("{{\"stream_triad_gb_s\": {:.4f}, \"threads\": {}, \"size\": {},\n \"kernels\": [",
                                triad, threads, size);
    for (std::size_t k = 0; k < results.size(); ++k) {
      const Result& r = results[k];
      s += fmt::format(
          "{}\n  {{\"name\": \"{}\", \"precision\": \"{}\", \"cells\": {}, \"mlups\": {:.4f}, \"mflups\": {:.4f}, "
          "\"step_s\": {:.6g}, \"bytes_per_cell\": {}, \"roofline_fraction\": {:.4f}, \"in_cache\": {}{}{}}}",
          k ? "," : "", r.name, r.precision, r.cells, r.mlups, r.mflups, r.step_s, r.bytes_per_cell, r.roofline,
          r.in_cache ? "true" : "false",
          r.of_memory >= 0 ? fmt::format(", \"memory_fraction\": {:.4f}", r.of_memory) : "",
          r.budget >= 0 ? fmt::format(", \"drum_budget_fraction\": {:.4f}", r.budget) : "");
    }
    s += "]}\n";
    try {
      lbm::write_file_atomic(json, s);
    } catch (const lbm::Error& e) {
      fmt::print(stderr, "lbm_bench: {}\n", e.what());
      return 1;
    }
  }
  return 0;
}
