// The optimised stream-collide kernels (collision/stream_collide_fast.hpp: vectorised pull, AA even
// and odd steps in place) against the reference kernel (collision/stream_collide.hpp), on random
// states with walls, gas and interface cells, gravity, mu(I) and Newtonian rheology, every
// optional output, float and double: the same populations to round-off, the same clip counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>

#include "lbm/collision/collision_models.hpp"
#include "lbm/collision/stream_collide.hpp"
#include "lbm/collision/stream_collide_fast.hpp"
#include "lbm/field/inplace_pdf.hpp"
#include "lbm/rheology/mu_i.hpp"
#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/free_surface_solver.hpp"
#include "lbm/solver/lattice_solver.hpp"

namespace lbm {
namespace {
using L = D3Q19;

template <Real T>
struct RandomState {
  Grid g;
  FlagField flags;
  PdfField<T> f;
  std::vector<T> fill, overburden;
  RandomState(const Grid& grid, unsigned seed, bool free_surface) : g(grid), flags(grid), f(grid) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), p(0, 1);
    fill.resize(std::size_t(g.size())), overburden.resize(std::size_t(g.size()));
    for (index_t n = 0; n < g.size(); ++n) {
      const double r = p(rng);
      // Mostly fluid, with walls, and (free surface) gas and interface cells in between.
      flags[n] = r < 0.12 ? kWall : (free_surface && r < 0.2 ? kGas : (free_surface && r < 0.35 ? kInterface : kFluid));
      fill[std::size_t(n)] = T(0.05 + 0.9 * p(rng));
      overburden[std::size_t(n)] = T(1e-4 * p(rng));
      const double drho = 0.01 * u(rng), ux = 0.05 * u(rng), uy = 0.05 * u(rng), uz = 0.05 * u(rng);
      const double usq = ux * ux + uy * uy + uz * uz;
      for (int i = 0; i < L::Q; ++i)
        f(n, i) = T(equilibrium_shifted<double>(i, drho, 1 + drho, ux, uy, uz, usq) + 2e-3 * L::w[i] * u(rng));
    }
  }
};

struct Case {
  KernelParams p;
  Case() {
    p.ax = 2e-5, p.ay = -1e-4, p.az = 3e-5;
    p.bounds = {0.5005, 800.0, 1e-9};
    p.rest_shift = 3e-7;
    p.interface_tau_min = 0.51;
  }
};

template <Real T>
double tolerance() {
  return sizeof(T) == 8 ? 1e-13 : 3e-5;
}

/// Largest difference over the liquid cells between the reference's B and a post-collision view.
template <Real T, class Post>
double worst_liquid(const PdfField<T>& ref, const Post& post, const FlagField& flags) {
  double worst = 0;
  for (index_t n = 0; n < ref.grid().size(); ++n) {
    if (!flags.is_liquid(n)) continue;
    for (int i = 0; i < L::Q; ++i) worst = std::max(worst, std::abs(double(ref(n, i)) - double(post(n, i))));
  }
  return worst;
}

template <Real T, class Rheology>
void check_pull(const Rheology& rheology, bool free_surface, int outputs, bool guo_second_moment) {
  // outputs: 0 none, 1 tau only (the vectorised path with tau kept), 2 every output
  const Grid g{13, 7, 6};
  RandomState<T> s(g, 11, free_surface);
  Case c;
  c.p.guo_second_moment = guo_second_moment;
  const std::size_t n = std::size_t(g.size());
  std::vector<T> tau_a(n, T(1)), tau_b(n, T(1));
  std::vector<T> sr_a(n), sr_b(n), pr_a(n), pr_b(n), st_a(6 * n), st_b(6 * n);
  StepOutputs<T> out_a{}, out_b{};
  if (outputs == 1) out_a.tau = tau_a.data(), out_b.tau = tau_b.data();
  if (outputs == 2) {
    out_a = {tau_a.data(), sr_a.data(), pr_a.data(), st_a.data()};
    out_b = {tau_b.data(), sr_b.data(), pr_b.data(), st_b.data()};
  }
  const T* fill = free_surface ? s.fill.data() : nullptr;
  const T* over = free_surface ? s.overburden.data() : nullptr;
  PdfField<T> ref(g), fast(g);
  const ClipCounts a = stream_collide_reference<T>(s.f, ref, s.flags, TRT{}, rheology, c.p,
                                                   outputs ? tau_a.data() : nullptr, out_a, fill, over);
  ActiveRows rows;
  rows.rebuild(s.flags);
  const ClipCounts b = stream_collide_fast<Streaming::kPull>(&s.f, fast, s.flags, rows, TRT{}, rheology, c.p,
                                                             outputs ? tau_b.data() : nullptr, out_b, fill, over);
  EXPECT_LT(worst_liquid(ref, fast, s.flags), tolerance<T>());
  EXPECT_EQ(a.updated, b.updated);
  EXPECT_EQ(a.at_min, b.at_min);
  EXPECT_EQ(a.at_max, b.at_max);
  EXPECT_EQ(a.unyielded, b.unyielded);
  EXPECT_GT(a.updated, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!s.flags.is_liquid(index_t(k))) continue;
    if (!outputs) continue;
    EXPECT_NEAR(tau_a[k], tau_b[k], tolerance<T>() * std::max(1.0, double(tau_a[k])));
    if (outputs == 1) continue;
    EXPECT_NEAR(pr_a[k], pr_b[k], tolerance<T>());
    EXPECT_NEAR(sr_a[k], sr_b[k], tolerance<T>());
    for (int d = 0; d < 6; ++d) EXPECT_NEAR(st_a[6 * k + d], st_b[6 * k + d], tolerance<T>());
  }
}

TEST(FastKernel, PullMatchesTheReference) {
  MuI m;
  m.d = 1.5, m.rho_p = 1 / 0.6;
  for (bool fs : {false, true})
    for (int outputs : {0, 1, 2}) {
      SCOPED_TRACE(testing::Message() << "free surface " << fs << ", outputs " << outputs);
      check_pull<double>(m, fs, outputs, false);
      check_pull<float>(m, fs, outputs, false);
      check_pull<double>(Newtonian{0.05}, fs, outputs, true);
      check_pull<double>(m, fs, outputs, true);
    }
  MuI lagged = m;
  lagged.solve = TauSolve::kLagged;
  check_pull<double>(lagged, false, 1, false);
  check_pull<float>(lagged, true, 1, false);
}

/// Two reference steps (A -> B -> C) against an AA even and an AA odd step in place. Between the
/// steps the slots of the cells that are not collided are set as a wall sweep would set them.
template <Real T, class Rheology>
void check_aa(const Rheology& rheology, const Grid& g) {
  RandomState<T> s(g, 5, false);
  Case c;
  PdfField<T> b(g), cc(g);
  InPlacePdf<T> aa(g);
  for (index_t n = 0; n < g.size(); ++n)
    for (int i = 0; i < L::Q; ++i) aa(n, i) = s.f(n, i);  // the layout after an odd step
  ActiveRows rows;
  rows.rebuild(s.flags);
  const StepOutputs<T> none{};
  const ClipCounts r1 = stream_collide_reference<T>(s.f, b, s.flags, TRT{}, rheology, c.p, nullptr, none);
  const ClipCounts f1 =
      stream_collide_fast<Streaming::kAAEven>(nullptr, aa.slots(), s.flags, rows, TRT{}, rheology, c.p, nullptr, none);
  aa.stepped();
  EXPECT_LT(worst_liquid(b, aa, s.flags), tolerance<T>());
  EXPECT_EQ(r1.updated, f1.updated);
  EXPECT_EQ(r1.at_max, f1.at_max);
  for (index_t n = 0; n < g.size(); ++n)
    if (!s.flags.is_liquid(n))
      for (int i = 0; i < L::Q; ++i) aa(n, i) = b(n, i) = s.f(n, i);
  stream_collide_reference<T>(b, cc, s.flags, TRT{}, rheology, c.p, nullptr, none);
  stream_collide_fast<Streaming::kAAOdd>(nullptr, aa.slots(), s.flags, rows, TRT{}, rheology, c.p, nullptr, none);
  aa.stepped();
  EXPECT_LT(worst_liquid(cc, aa, s.flags), tolerance<T>());
}

TEST(FastKernel, InPlaceAAStepsMatchTheReference) {
  MuI m;
  m.d = 1.5, m.rho_p = 1 / 0.6;
  for (const Grid g : {Grid{13, 7, 6}, Grid{40, 3, 4}, Grid{1, 9, 8}, Grid{2, 5, 3}}) {
    SCOPED_TRACE(testing::Message() << g.nx << "x" << g.ny << "x" << g.nz);
    check_aa<double>(m, g);
    check_aa<float>(m, g);
    check_aa<double>(Newtonian{0.1}, g);
  }
}

/// A periodic slab of a drum: a rotating cylinder wall (interpolated, moving) under gravity along -y.
SolverSetup drum_setup(const Grid& grid, const Vec3& centre, double radius, double omega, double ay) {
  SolverSetup s;
  s.grid = grid;
  s.walls = {cylinder_inner_wall(centre, radius, rotating_about_z(centre, omega))};
  s.kernel.ay = ay;
  s.kernel.bounds = {0.505, 300.0, 1e-9};
  return s;
}

MuI grains() {
  MuI m;
  m.d = 1.0, m.rho_p = 1 / 0.6;
  return m;
}

/// The single-phase solver (AA in place) and the free-surface solver on two lattices (its layout on
/// MPI ranks) with every cell liquid run the same physics: a drum with moving interpolated walls
/// under gravity, mu(I).
TEST(FastKernel, InPlaceSolverMatchesTheTwoLatticeSolverInADrum) {
  const SolverSetup s = drum_setup({24, 24, 3}, Vec3(11.6, 11.3, 0), 10.2, -0.004, -2e-5);
  const MuI m = grains();
  LatticeSolver<double, TRT, MuI> inplace(s, TRT{}, m);
  FreeSurfaceSolver<double, TRT, MuI, Kernel::kFast, Layout::kTwoLattice> two(s, TRT{}, m);
  auto state = [&](int, int y, int) {
    const double rho = 1.0 + 3.0 * 2e-5 * (12.0 - y);
    return Macro{rho, 0.0, 0.0, 0.0};
  };
  inplace.initialise(state);
  two.initialise([&](int x, int y, int z) {
    const Macro mm = state(x, y, z);
    return LiquidState{1.0, mm.rho, 0.0, 0.0, 0.0};
  });
  for (int k = 0; k < 41; ++k) inplace.step(), two.step();
  double worst = 0, speed = 0;
  for (index_t n = 0; n < s.grid.size(); ++n) {
    if (!inplace.flags().is_fluid(n)) continue;
    const Macro a = inplace.macro(n), b = two.macro(n);
    worst = std::max({worst, std::abs(a.rho - b.rho), std::abs(a.ux - b.ux), std::abs(a.uy - b.uy)});
    speed = std::max(speed, std::hypot(a.ux, a.uy));
  }
  EXPECT_GT(speed, 1e-3) << "the wall drives the flow";
  EXPECT_LT(worst, 1e-13);
  EXPECT_NEAR(inplace.total_mass(), two.total_mass(), 1e-9);
}

/// A half-full rotating drum (interface cells, conversions, gas) with mu(I), and its initial state.
SolverSetup half_full_drum() { return drum_setup({30, 30, 4}, Vec3(14.5, 14.5, 0), 13.0, -0.01, -1e-4); }
LiquidState half_full_state(int, int y, int) {
  const double fill = std::clamp(13.3 - double(y), 0.0, 1.0);
  return LiquidState{fill, 1.0 + 3e-4 * std::max(0.0, 13.3 - y), 0.0, 0.0, 0.0};
}
/// That drum after `steps` steps with kernel K and layout Lay.
template <Kernel K, Layout Lay = K == Kernel::kFast ? Layout::kInPlace : Layout::kTwoLattice>
auto half_full_drum_after(long steps) {
  auto solver = std::make_unique<FreeSurfaceSolver<double, TRT, MuI, K, Lay>>(half_full_drum(), TRT{}, grains());
  solver->initialise(half_full_state);
  solver->run(steps);
  return solver;
}

/// fn(n) for every liquid cell of two solvers whose flags must be the same in every cell; returns
/// the interface cells (-1 where a flag differs).
template <class A, class B, class Fn>
int for_each_liquid_of_both(const A& a, const B& b, Fn&& fn) {
  int interface = 0;
  for (index_t n = 0; n < a.grid().size(); ++n) {
    if (a.flags()[n] != b.flags()[n]) {
      ADD_FAILURE() << "cell " << n << " has flags " << int(a.flags()[n]) << " and " << int(b.flags()[n]);
      return -1;
    }
    if (!a.flags().is_liquid(n)) continue;
    interface += a.flags().is_interface(n);
    fn(n);
  }
  return interface;
}

/// The free-surface solver with the vectorised kernel and with the reference kernel: the half-full
/// drum, 60 steps.
TEST(FastKernel, FreeSurfaceDrumMatchesTheReferenceKernel) {
  const auto ref = half_full_drum_after<Kernel::kReference>(60);
  const auto fast = half_full_drum_after<Kernel::kFast>(60);
  double worst = 0;
  const int interface = for_each_liquid_of_both(*ref, *fast, [&](index_t n) {
    const Macro a = ref->macro(n), b = fast->macro(n);
    worst = std::max({worst, std::abs(a.rho - b.rho), std::abs(a.ux - b.ux), std::abs(a.uy - b.uy),
                      std::abs(ref->mass(n) - fast->mass(n))});
  });
  EXPECT_GT(interface, 20);
  EXPECT_LT(worst, 1e-13);
  EXPECT_NEAR(ref->total_mass(), fast->total_mass(), 1e-10);
}

/// The free-surface solver streamed in place (the AA pattern) and on two lattices: the half-full
/// drum, 61 steps (so that both AA layouts are read and written). Every sweep but the kernel reads
/// the populations through the layout's map, so the two run the same arithmetic on the same
/// values: the same to the bit.
TEST(FastKernel, FreeSurfaceDrumInPlaceMatchesTwoLattices) {
  const auto two = half_full_drum_after<Kernel::kFast, Layout::kTwoLattice>(61);
  const auto inplace = half_full_drum_after<Kernel::kFast, Layout::kInPlace>(61);
  double worst = 0;
  const int interface = for_each_liquid_of_both(*two, *inplace, [&](index_t n) {
    for (int i = 0; i < D3Q19::Q; ++i)
      worst = std::max(worst, std::abs(two->populations()(n, i) - inplace->populations()(n, i)));
    worst = std::max(worst, std::abs(two->mass(n) - inplace->mass(n)));
  });
  EXPECT_GT(interface, 20);
  EXPECT_EQ(worst, 0.0) << "the serial run (in place) and the MPI ranks (two lattices) agree bit for bit";
  EXPECT_EQ(two->total_mass(), inplace->total_mass());
}

/// A state saved through visit_state() after an odd and after an even number of steps (the two AA
/// layouts) and loaded into a fresh solver continues bit for bit; the saved arrays are the
/// two-lattice solver's (population i of each cell), so either layout reads the other's.
TEST(FastKernel, InPlaceStateSavedAndLoadedContinuesBitForBit) {
  const SolverSetup s = half_full_drum();
  const MuI m = grains();
  using InPlace = FreeSurfaceSolver<double, TRT, MuI>;
  using Two = FreeSurfaceSolver<double, TRT, MuI, Kernel::kFast, Layout::kTwoLattice>;
  static_assert(InPlace::kInPlace && !Two::kInPlace);
  // As a checkpoint is written: the scratch slots of gas and wall cells cleared first.
  auto save = [](auto& solver) {
    solver.clear_scratch();
    std::vector<std::vector<char>> arrays;
    solver.visit_state([&](const char*, auto* p, std::size_t n) {
      const auto* b = reinterpret_cast<const char*>(p);
      arrays.emplace_back(b, b + n * sizeof(*p));
    });
    return arrays;
  };
  auto load = [](auto& solver, const std::vector<std::vector<char>>& arrays, long steps) {
    std::size_t k = 0;
    solver.visit_state([&](const char*, auto* p, std::size_t n) {
      ASSERT_EQ(arrays[k].size(), n * sizeof(*p));
      std::memcpy(p, arrays[k].data(), arrays[k].size());
      ++k;
    });
    solver.state_loaded(steps);
  };
  for (long first : {33L, 34L}) {
    InPlace a(s, TRT{}, m), b(s, TRT{}, m);
    Two c(s, TRT{}, m);
    a.initialise(half_full_state), b.initialise(half_full_state), c.initialise(half_full_state);
    a.run(first);
    const auto saved = save(a);
    EXPECT_TRUE(save(a) == saved) << "saving twice saves the same";
    load(b, saved, first);
    load(c, saved, first);
    a.run(21), b.run(21), c.run(21);
    const auto end = save(a);
    EXPECT_TRUE(end == save(b)) << first << " steps, then 21: in place, loaded in place";
    EXPECT_TRUE(end == save(c)) << first << " steps, then 21: in place, loaded into two lattices";
  }
}

}  // namespace
}  // namespace lbm
