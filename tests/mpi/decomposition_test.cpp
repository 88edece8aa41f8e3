// The free-surface and colour-gradient solvers on MPI ranks against the serial run
// (parallel/distributed.hpp): after N steps every array of the state, gathered from the ranks'
// owned blocks, is bit-identical to the serial solver's, for every split of the box the rank
// count allows (y, z, and both).
// Run by CTest under `mpirun --oversubscribe -np 2` and `-np 4` (label `mpi`), and on one rank
// without a launcher.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "lbm/case/case.hpp"
#include "lbm/parallel/checkpoint.hpp"
#include "lbm/parallel/distributed.hpp"
#include "lbm/scene/scene.hpp"

using namespace lbm;
using namespace lbm::parallel;

namespace {

/// The serial solver streams in place; a rank's block keeps two lattices (solver/free_surface_solver.hpp).
template <class T>
using Solver = FreeSurfaceSolver<T, TRT, MuI>;
template <class T>
using RankSolver = FreeSurfaceSolver<T, TRT, MuI, Kernel::kFast, Layout::kTwoLattice>;

struct Arrays {
  std::vector<std::string> names;
  std::vector<std::vector<char>> bytes;
};

template <class S>
Arrays serial_state(S& s) {
  Arrays a;
  s.clear_scratch();
  s.visit_state([&](const char* name, auto* p, std::size_t n) {
    a.names.emplace_back(name);
    const auto* b = reinterpret_cast<const char*>(p);
    a.bytes.emplace_back(b, b + n * sizeof(*p));
  });
  return a;
}

template <class S>
Arrays gathered_state(Distributed<S>& d) {
  Arrays a;
  d.solver().clear_scratch();
  d.solver().visit_state([&](const char* name, auto* p, std::size_t n) {
    a.names.emplace_back(name);
    const auto global = gather_array(d, p, n);  // a value of the whole state: the rank's own
    const auto* b = reinterpret_cast<const char*>(global.data());
    a.bytes.emplace_back(b, b + global.size() * sizeof(global[0]));
  });
  return a;
}

// A drum with end walls, half full (the free surface at the centre, where a cut along y falls),
// long enough to be cut along its axis too, turning fast enough to roll.
const std::vector<std::string> kEndWalls = {"drum.axial=\"walls\"", "drum.length=0.1", "numerics.cells_across=40",
                                            "drum.fill=0.5",        "drum.omega=2.0",  "drum.spin_up=0.05"};

Scene scene_of(const std::vector<std::string>& sets) { return build_scene(Case::load(std::nullopt, sets)); }

double wall_speed(const Scene& sc, long k) {
  return sc.spin_up_steps > 0 ? std::min(1.0, double(k) / sc.spin_up_steps) : 1.0;
}

/// The serial run of `steps` on the root; empty elsewhere.
template <class T>
Arrays serial_run(const Scene& sc, long steps, double* mass = nullptr) {
  if (!Session::world().root()) return {};
  Solver<T> s(sc.setup, TRT{}, std::get<lbm::MuI>(sc.law));
  s.initialise(sc.initial);
  for (long k = 0; k < steps; ++k) s.set_wall_speed(wall_speed(sc, k)), s.step();
  if (mass) *mass = s.total_mass();
  return serial_state(s);
}

/// The names of the arrays that differ (the root's verdict, on every rank).
std::string differences(const Arrays& want, const Arrays& got) {
  const Communicator& comm = Session::world();
  std::string differ;
  if (comm.root()) {
    if (want.names != got.names) differ = "the arrays' names";
    for (std::size_t i = 0; differ.empty() && i < want.names.size(); ++i)
      if (want.bytes[i] != got.bytes[i]) differ += want.names[i] + " ";
  }
  std::int64_t n = std::int64_t(differ.size());
  comm.broadcast(&n, sizeof n);
  differ.resize(std::size_t(n));
  comm.broadcast(differ.data(), differ.size());
  return differ;
}

/// Runs `steps` on the ranks split as `dims` with `width` halo layers and on the root alone;
/// returns the names of the arrays that differ (the same answer on every rank).
template <class T = double>
std::string compare(const Scene& sc, std::array<int, 3> dims, int width, long steps, double* mass_diff = nullptr) {
  const Communicator& comm = Session::world();
  const Block b = make_block(sc.setup.grid, dims, comm.rank(), width);
  Distributed<RankSolver<T>> d(sc.setup, b, comm, TRT{}, std::get<lbm::MuI>(sc.law));
  d.initialise(sc.initial);
  for (long k = 0; k < steps; ++k) d.solver().set_wall_speed(wall_speed(sc, k)), d.step();
  const double mass = d.total_mass();
  const Arrays got = gathered_state(d);
  double serial_mass = 0;
  const Arrays want = serial_run<T>(sc, steps, &serial_mass);
  if (mass_diff) *mass_diff = comm.root() ? mass - serial_mass : 0.0;
  return differences(want, got);
}

/// The splits of `ranks` ranks over y and z this box allows with the model's halo.
std::vector<std::array<int, 3>> splits(const Grid& g, int ranks, int halo = kFreeSurfaceHalo) {
  std::vector<std::array<int, 3>> out;
  for (int py = 1; py <= ranks; ++py)
    if (ranks % py == 0) {
      const int pz = ranks / py;
      if ((py == 1 || g.ny / py >= halo) && (pz == 1 || g.nz / pz >= halo)) out.push_back({1, py, pz});
    }
  return out;
}

std::string name(std::array<int, 3> d) { return std::to_string(d[1]) + "x" + std::to_string(d[2]); }

/// Every split the rank count allows: the state and the mass after 300 steps equal the serial
/// run's, in double (and in float if asked).
void expect_identical_on_every_split(const Scene& sc, bool also_float) {
  const auto ds = splits(sc.setup.grid, Session::world().size());
  ASSERT_FALSE(ds.empty());
  for (const auto& d : ds) {
    double dm = 1;
    EXPECT_EQ(compare(sc, d, kFreeSurfaceHalo, 300, &dm), "") << "split " << name(d);
    EXPECT_EQ(dm, 0.0) << "split " << name(d);
    if (also_float) {
      EXPECT_EQ(compare<float>(sc, d, kFreeSurfaceHalo, 300), "") << "float, split " << name(d);
    }
  }
}

// The default case (a periodic slab 4 cells thick: cut along y only).
TEST(Decomposition, DefaultCaseIsBitIdentical) { expect_identical_on_every_split(scene_of({}), false); }

// A drum with end walls, spun up, cut along y, z or both; in double and in float.
TEST(Decomposition, DrumWithEndWallsIsBitIdentical) { expect_identical_on_every_split(scene_of(kEndWalls), true); }

// Restart across rank counts: MPI.np2 writes a checkpoint of the end-wall drum at step 150
// (FIXTURES_SETUP); MPI.one_rank and MPI.np4 continue it to 300 on their own split and must
// match the serial 300 steps bit for bit.
constexpr long kCheckpointStep = 150, kRestartEnd = 300;

std::string checkpoint_path() {
  const char* dir = std::getenv("LBM_MPI_DIR");
  return std::string(dir ? dir : ".") + "/mpi_restart_np2.h5";
}

TEST(Decomposition, CheckpointWrittenOnTwoRanks) {
  const Communicator& comm = Session::world();
  ASSERT_EQ(comm.size(), 2) << "written by the 2-rank run (MPI.np2 runs it, the others filter it out)";
  const Scene sc = scene_of(kEndWalls);
  const Block b = make_block(sc.setup.grid, {1, 1, 2}, comm.rank(), kFreeSurfaceHalo);
  Distributed<RankSolver<double>> d(sc.setup, b, comm, TRT{}, std::get<lbm::MuI>(sc.law));
  d.initialise(sc.initial);
  for (long k = 0; k < kCheckpointStep; ++k) d.solver().set_wall_speed(wall_speed(sc, k)), d.step();
  io::Checkpoint meta;
  meta.numbers = {{"step", double(kCheckpointStep)}, {"ranks", 2.0}};
  EXPECT_EQ(write_checkpoint(checkpoint_path(), d, meta), "");
  // Each rank wrote its piece; the manifest, read whole as a serial checkpoint, holds the same
  // arrays as the gather of the ranks' blocks.
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(checkpoint_path()).parent_path() /
                                      io::piece_file(checkpoint_path(), comm.rank())));
  const Arrays gathered = gathered_state(d);
  Arrays read;
  if (comm.root()) {
    const io::Checkpoint c = io::read_checkpoint(checkpoint_path());
    d.solver().visit_state([&](const char* name, auto* p, std::size_t) {
      using V = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
      const auto& v = io::array_of<V>(c, name);
      read.names.emplace_back(name);
      const auto* b = reinterpret_cast<const char*>(v.data());
      read.bytes.emplace_back(b, b + v.size() * sizeof(V));
    });
  }
  EXPECT_EQ(differences(gathered, read), "");  // collective
}

TEST(Decomposition, RestartFromTwoRanksIsBitIdentical) {
  const Communicator& comm = Session::world();
  ASSERT_NE(comm.size(), 2) << "continued by the 1- and 4-rank runs (MPI.np2 filters it out)";
  ASSERT_TRUE(std::filesystem::exists(checkpoint_path())) << checkpoint_path() << ": run MPI.np2 first";
  const Scene sc = scene_of(kEndWalls);
  for (const auto& dims : splits(sc.setup.grid, comm.size())) {
    const Block b = make_block(sc.setup.grid, dims, comm.rank(), kFreeSurfaceHalo);
    Distributed<RankSolver<double>> d(sc.setup, b, comm, TRT{}, std::get<lbm::MuI>(sc.law));
    d.initialise(sc.initial);
    const io::Checkpoint c = read_checkpoint(checkpoint_path(), d);
    EXPECT_EQ(c.number("ranks"), 2.0);
    for (long k = kCheckpointStep; k < kRestartEnd; ++k) d.solver().set_wall_speed(wall_speed(sc, k)), d.step();
    EXPECT_EQ(differences(serial_run<double>(sc, kRestartEnd), gathered_state(d)), "") << "split " << name(dims);
  }
}

// The halo must be wide enough: with one layer the owned cells next to the cut see wrong
// neighbours within a step, and the fields differ (the test can tell).
TEST(Decomposition, TooNarrowAHaloBreaksTheIdentity) {
  ASSERT_GE(Session::world().size(), 2) << "needs 2 ranks (MPI.one_rank filters it out)";
  const Scene sc = scene_of(kEndWalls);
  EXPECT_NE(compare(sc, {1, Session::world().size(), 1}, 1, 50), "");
}

// The colour-gradient model (solver/colour_gradient_solver.hpp): the end-wall drum of grains
// (mu(I)) in a liquid, cut the same ways. Its step's global couplings are the liquid's pressure
// level and each colour's wall mass and total, summed exactly.
const std::vector<std::string> kColourDrum = [] {
  std::vector<std::string> v = kEndWalls;
  for (const char* s : {"ambient.model=\"colour_gradient\"", "numerics.wall=\"half_way\"", "ambient.nu=2e-4"})
    v.emplace_back(s);
  return v;
}();

/// As compare(), for the colour-gradient solver; *mass_diff: the largest difference of a colour's
/// global mass from the serial one.
template <class T = double>
std::string compare_colour(const Scene& sc, std::array<int, 3> dims, int width, long steps,
                           double* mass_diff = nullptr) {
  const Communicator& comm = Session::world();
  const Block b = make_block(sc.colour().setup.grid, dims, comm.rank(), width);
  Distributed<ColourGradientSolver<T>> d(sc.colour().setup, b, comm);
  d.initialise(colour_gradient_initial(sc));
  for (long k = 0; k < steps; ++k) d.solver().set_wall_speed(wall_speed(sc, k)), d.step();
  const std::array<double, 2> m = d.masses();
  const Arrays got = gathered_state(d);
  Arrays want;
  std::array<double, 2> serial_m{0, 0};
  if (comm.root()) {
    ColourGradientSolver<T> s(sc.colour().setup);
    s.initialise(colour_gradient_initial(sc));
    for (long k = 0; k < steps; ++k) s.set_wall_speed(wall_speed(sc, k)), s.step();
    serial_m = s.masses();
    want = serial_state(s);
  }
  if (mass_diff) *mass_diff = comm.root() ? std::max(std::abs(m[0] - serial_m[0]), std::abs(m[1] - serial_m[1])) : 0.0;
  return differences(want, got);
}

// Every split the rank count allows, in double and float: the state (both colours' populations,
// float's carried roundings, the liquid level) and each colour's mass after 150 steps equal the
// serial run's.
TEST(ColourDecomposition, DrumOfGrainsInALiquidIsBitIdentical) {
  const Scene sc = scene_of(kColourDrum);
  ASSERT_TRUE(sc.colour_gradient());
  ASSERT_TRUE(sc.colour().setup.grains.has_value());
  const auto ds = splits(sc.colour().setup.grid, Session::world().size(), kColourGradientHalo);
  ASSERT_FALSE(ds.empty());
  for (const auto& d : ds) {
    double dm = 1;
    EXPECT_EQ(compare_colour(sc, d, kColourGradientHalo, 150, &dm), "") << "split " << name(d);
    EXPECT_EQ(dm, 0.0) << "split " << name(d);
    EXPECT_EQ(compare_colour<float>(sc, d, kColourGradientHalo, 150), "") << "float, split " << name(d);
  }
}

TEST(ColourDecomposition, TooNarrowAHaloBreaksTheIdentity) {
  ASSERT_GE(Session::world().size(), 2) << "needs 2 ranks (MPI.one_rank filters it out)";
  const Scene sc = scene_of(kColourDrum);
  EXPECT_NE(compare_colour(sc, {1, Session::world().size(), 1}, 1, 50), "");
}

}  // namespace

int main(int argc, char** argv) {
  Session mpi;
  ::testing::InitGoogleTest(&argc, argv);
  if (!Session::world().root()) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  return RUN_ALL_TESTS();
}
