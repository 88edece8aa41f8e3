// Checkpoints and restarts: a drum run stopped at its midpoint, or interrupted by SIGINT at an
// arbitrary step, and continued with --restart ends with the same fields, bit for bit, as the
// uninterrupted run (double and float); a checkpoint of another case or precision is refused; the
// same run with 1 and 2 threads gives the same fields bit for bit.
#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "lbm/case/case.hpp"
#include "lbm/io/checkpoint.hpp"
#include "lbm/run/runner.hpp"
#include "lbm/scene/scene.hpp"

namespace lbm {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kDrum = {"numerics.cells_across=32", "drum.length=0.0125", "run.output_interval=0.1",
                                        "drum.spin_up=0.2"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

int run(const fs::path& dir, const std::vector<std::string>& sets, std::optional<std::string> restart = {}) {
  const Case c = Case::load(std::nullopt, sets);
  const Scene s = build_scene(c);
  return run_scene(c, s, {dir, true, "restart_test", restart});
}

fs::path newest_checkpoint(const fs::path& dir) {
  std::vector<fs::path> all;
  for (const auto& e : fs::directory_iterator(dir / "checkpoint")) all.push_back(e.path());
  std::sort(all.begin(), all.end());
  return all.back();
}

/// Number of array entries that differ between the newest checkpoints of two runs.
long differences(const fs::path& a, const fs::path& b) {
  const io::Checkpoint x = io::read_checkpoint(newest_checkpoint(a).string());
  const io::Checkpoint y = io::read_checkpoint(newest_checkpoint(b).string());
  EXPECT_EQ(x.number("step"), y.number("step"));
  long diff = 0;
  auto compare = [&](const auto& mx, const auto& my) {
    for (const auto& [name, v] : mx) {
      const auto& w = my.at(name);
      EXPECT_EQ(v.size(), w.size()) << name;
      for (std::size_t k = 0; k < std::min(v.size(), w.size()); ++k) diff += !(v[k] == w[k]);
    }
  };
  compare(x.f64, y.f64), compare(x.f32, y.f32), compare(x.u8, y.u8);
  return diff;
}

void stopped_at_midpoint(const std::string& precision) {
  const fs::path tmp = fs::temp_directory_path() / ("lbm_restart_" + precision);
  fs::remove_all(tmp);
  const auto sets = with(kDrum, {"numerics.precision=" + precision});
  ASSERT_EQ(run(tmp / "whole", with(sets, {"run.end_time=1.0"})), 0);
  ASSERT_EQ(run(tmp / "halves", with(sets, {"run.end_time=0.5"})), 0);
  ASSERT_EQ(run(tmp / "halves", with(sets, {"run.end_time=1.0"}), newest_checkpoint(tmp / "halves").string()), 0);
  const long diff = differences(tmp / "whole", tmp / "halves");
  std::printf("%s drum stopped at 0.5 s and restarted: %ld array entries differ at 1.0 s\n", precision.c_str(), diff);
  EXPECT_EQ(diff, 0);
  // The time series continues without a gap or a repeated row.
  std::ifstream a(tmp / "whole" / "timeseries.csv"), b(tmp / "halves" / "timeseries.csv");
  std::string la, lb;
  long rows = 0;
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    EXPECT_EQ(la.substr(0, la.find(',', la.find(',') + 1)), lb.substr(0, lb.find(',', lb.find(',') + 1)));
    ++rows;
  }
  EXPECT_FALSE(std::getline(b, lb));
  EXPECT_EQ(rows, 12);
}

TEST(Restart, StoppedAtTheMidpointEndsBitIdenticalDouble) { stopped_at_midpoint("double"); }
TEST(Restart, StoppedAtTheMidpointEndsBitIdenticalFloat) { stopped_at_midpoint("float"); }

void interrupted_by_sigint(const std::string& precision) {
  const fs::path tmp = fs::temp_directory_path() / ("lbm_restart_sigint_" + precision);
  fs::remove_all(tmp);
  const auto sets = with(kDrum, {"run.end_time=1.0", "numerics.precision=" + precision});
  ASSERT_EQ(run(tmp / "whole", sets), 0);
  // Interrupt once the run has written its second snapshot: well inside the run however fast it is
  // (a fixed delay outlived the whole run once the kernels got faster).
  std::thread killer([&] {
    const fs::path second = tmp / "cut" / "vtk" / "drum_000002.vti";
    for (int k = 0; k < 60000 && !fs::exists(second); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::raise(SIGINT);
  });
  const int rc = run(tmp / "cut", sets);
  killer.join();
  ASSERT_EQ(rc, 130);
  std::ifstream summary(tmp / "cut" / "summary.json");
  std::stringstream text;
  text << summary.rdbuf();
  EXPECT_NE(text.str().find("\"status\": \"interrupted\""), std::string::npos) << text.str();
  const io::Checkpoint cut = io::read_checkpoint(newest_checkpoint(tmp / "cut").string());
  std::printf("interrupted at step %.0f\n", cut.number("step"));
  ASSERT_EQ(run(tmp / "cut", sets, newest_checkpoint(tmp / "cut").string()), 0);
  EXPECT_EQ(differences(tmp / "whole", tmp / "cut"), 0);
}

TEST(Restart, InterruptedBySigintContinuesBitIdenticalDouble) { interrupted_by_sigint("double"); }
TEST(Restart, InterruptedBySigintContinuesBitIdenticalFloat) { interrupted_by_sigint("float"); }

/// The drum with end walls, 32 x 32 x 8 cells: every loop that may split across threads does
/// (each has more than 4096 cells or 256 wall cells).
const std::vector<std::string> kEndWalls = {"drum.axial=walls", "drum.length=0.05"};

/// The same run with 1 and with 2 OpenMP threads: every array of the final checkpoint equal.
void thread_count_independent(const std::string& precision) {
  const fs::path tmp = fs::temp_directory_path() / ("lbm_threads_" + precision);
  fs::remove_all(tmp);
  const auto sets = with(with(kDrum, kEndWalls), {"run.end_time=0.5", "numerics.precision=" + precision});
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  ASSERT_EQ(run(tmp / "one", sets), 0);
  omp_set_num_threads(2);
  ASSERT_EQ(run(tmp / "two", sets), 0);
  omp_set_num_threads(before);
  const long diff = differences(tmp / "one", tmp / "two");
  std::printf("%s drum with end walls: %ld array entries differ between 1 and 2 threads\n", precision.c_str(), diff);
  EXPECT_EQ(diff, 0);
}

TEST(Determinism, OneAndTwoThreadsGiveTheSameFieldsDouble) { thread_count_independent("double"); }
TEST(Determinism, OneAndTwoThreadsGiveTheSameFieldsFloat) { thread_count_independent("float"); }

TEST(Restart, CheckpointOfAnotherCaseOrPrecisionIsRefused) {
  const fs::path tmp = fs::temp_directory_path() / "lbm_restart_refused";
  fs::remove_all(tmp);
  ASSERT_EQ(run(tmp, with(kDrum, {"run.end_time=0.2"})), 0);
  const std::string cp = newest_checkpoint(tmp).string();
  auto message = [&](const std::vector<std::string>& sets) {
    try {
      run(tmp, with(kDrum, sets), cp);
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string other = message({"drum.omega=1.0"});
  std::printf("%s\n", other.c_str());
  EXPECT_NE(other.find("different case"), std::string::npos);
  EXPECT_NE(other.find("omega"), std::string::npos);
  EXPECT_NE(message({"numerics.precision=float"}).find("written in double precision"), std::string::npos);
  EXPECT_EQ(message({"run.end_time=0.3"}), "");  // the run keys may change
  std::ofstream("/tmp/lbm_not_a_checkpoint.h5") << "hello";
  EXPECT_THROW(io::read_checkpoint("/tmp/lbm_not_a_checkpoint.h5"), Error);
}

}  // namespace
}  // namespace lbm
