// The case: defaults, overrides, and the messages of bad input (file:line:column, key, value,
// what would be accepted). The bad-input corpus of the reliability work builds on these.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lbm/case/case.hpp"
#include "lbm/scene/scene.hpp"

namespace lbm {
namespace {

std::string write_case(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("lbm_case_test_" + name + ".toml");
  std::ofstream(path) << text;
  return path.string();
}

std::string error_of(const std::optional<std::string>& file, const std::vector<std::string>& sets = {}) {
  try {
    Case::load(file, sets);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

TEST(Case, DefaultCaseHasEveryKeyOfTheSchema) {
  const Case c = Case::load(std::nullopt);
  EXPECT_EQ(c.text("scene.kind"), "drum");
  EXPECT_DOUBLE_EQ(c.real("drum.radius"), 0.1);
  EXPECT_EQ(c.integer("numerics.cells_across"), 64);
  EXPECT_FALSE(c.real_or_auto("numerics.tau_max"));
  for (const KeySpec& k : case_schema())
    EXPECT_NE(c.resolved_toml().find(std::string(k.key).substr(std::string(k.key).find('.') + 1) + " = "),
              std::string::npos)
        << k.key;
}

TEST(Case, FileOverridesDefaultsAndSetOverridesTheFile) {
  const auto f = write_case("override", "[drum]\nomega = 4.05\nfill = 0.5\n");
  const Case c = Case::load(f, {"drum.omega=8.81", "scene.kind=incline", "numerics.tau_max=300"});
  EXPECT_DOUBLE_EQ(c.real("drum.omega"), 8.81);
  EXPECT_DOUBLE_EQ(c.real("drum.fill"), 0.5);
  EXPECT_EQ(c.text("scene.kind"), "incline");  // a bare word is a string
  EXPECT_DOUBLE_EQ(*c.real_or_auto("numerics.tau_max"), 300.0);
  EXPECT_NE(c.locate("drum.fill").find(f + ":3:8"), std::string::npos) << c.locate("drum.fill");
  EXPECT_NE(c.locate("drum.omega").find("--set drum.omega=8.81"), std::string::npos);
}

TEST(Case, ResolvedCaseReadsBackToItself) {
  const auto f = write_case("resolved_in", "[material]\nmu_s = 0.32\nmu_m = 0.6\n");
  const Case c = Case::load(f);
  const std::string resolved = c.resolved_toml({{"dx_m", "0.001"}});
  const Case again = Case::load(write_case("resolved_out", resolved));
  EXPECT_DOUBLE_EQ(again.real("material.mu_s"), 0.32);
  EXPECT_DOUBLE_EQ(again.real("drum.radius"), c.real("drum.radius"));
  EXPECT_EQ(again.text("numerics.precision"), c.text("numerics.precision"));
}

TEST(Case, UnknownKeyNamesTheNearestOne) {
  const auto f = write_case("unknown", "[drum]\nradius = 0.1\nomgea = 3\n");
  const std::string e = error_of(f);
  std::printf("%s\n", e.c_str());
  EXPECT_NE(e.find(f + ":3:1"), std::string::npos);
  EXPECT_NE(e.find("unknown key 'drum.omgea'"), std::string::npos);
  EXPECT_NE(e.find("did you mean 'drum.omega'"), std::string::npos);
  // A key in the wrong section is found by its name.
  EXPECT_NE(error_of(write_case("section", "[drum]\nmu_s = 0.3\n")).find("did you mean 'material.mu_s'"),
            std::string::npos);
}

TEST(Case, WrongTypeAndRangeSayWhatIsAccepted) {
  const std::string t = error_of(write_case("type", "[drum]\nfill = \"half\"\n"));
  std::printf("%s\n", t.c_str());
  EXPECT_NE(t.find(":2:8: drum.fill = \"half\": not a number; accepted: a number in (0, 1]"), std::string::npos);
  const std::string r = error_of(write_case("range", "[drum]\nfill = 1.5\n"));
  EXPECT_NE(r.find("drum.fill = 1.5: out of range; accepted: a number in (0, 1]"), std::string::npos) << r;
  EXPECT_NE(error_of(write_case("zero", "[drum]\nradius = 0\n")).find("out of range"), std::string::npos);
  const std::string ch = error_of(write_case("choice", "[material]\nmodel = \"bingham\"\n"));
  EXPECT_NE(ch.find("accepted: one of \"mu_i\", \"mu_i_regularised\", \"newtonian\""), std::string::npos) << ch;
  const std::string i = error_of(write_case("int", "[numerics]\ncells_across = 64.5\n"));
  EXPECT_NE(i.find("not an integer"), std::string::npos) << i;
  EXPECT_NE(error_of(std::nullopt, {"drum.fill=2"}).find("--set drum.fill=2"), std::string::npos);
}

TEST(Case, UnreadableEmptyAndMalformedFiles) {
  EXPECT_NE(error_of("/nonexistent/case.toml").find("cannot read the case file"), std::string::npos);
  EXPECT_NE(error_of(write_case("empty", "\n  \n")).find("the case file is empty"), std::string::npos);
  const std::string p = error_of(write_case("syntax", "[drum]\nradius = = 3\n"));
  std::printf("%s\n", p.c_str());
  EXPECT_NE(p.find(":2:"), std::string::npos) << p;
  const std::string top = error_of(write_case("top", "radius = 0.1\n"));
  EXPECT_NE(top.find("keys belong in sections"), std::string::npos) << top;
  EXPECT_NE(error_of(std::nullopt, {"drum.omega"}).find("expected section.key=value"), std::string::npos);
  EXPECT_NE(error_of(write_case("utf8", "[scene]\nkind = \"dr\xff\"\n")).find(":2:"), std::string::npos);
}

TEST(Case, InconsistentValuesAreRefusedByTheScene) {
  auto scene_error = [](const std::vector<std::string>& sets) {
    try {
      build_scene(Case::load(std::nullopt, sets));
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(scene_error({"material.mu_m=0.3"}).find("mu_m must exceed mu_s"), std::string::npos);
  EXPECT_NE(scene_error({"run.output_interval=20"}).find("longer than the run"), std::string::npos);
  // The colour gradient: half-way walls only, a density ratio of at most 10, a fluid tau of 0.505.
  EXPECT_NE(scene_error({"ambient.model=colour_gradient"}).find("the interpolated wall is built for the free surface"),
            std::string::npos);
  const std::vector<std::string> cg{"ambient.model=colour_gradient", "numerics.wall=half_way"};
  auto with = [&](std::vector<std::string> v, const std::string& more) {
    v.push_back(more);
    return v;
  };
  EXPECT_NE(scene_error(with(cg, "ambient.rho=1.2")).find("past the largest density ratio"), std::string::npos);
  EXPECT_NE(scene_error(with(cg, "ambient.nu=1e-6")).find("is below 0.505"), std::string::npos);
  EXPECT_EQ(scene_error(cg), "");
  const Scene s = build_scene(Case::load(std::nullopt, cg));
  EXPECT_TRUE(s.colour_gradient());
  EXPECT_NEAR(s.colour().density_ratio, 1.476, 1e-12);
  // The grains' compressibility budget and Mach number, with their sound speed c_s / sqrt(1.476).
  EXPECT_NEAR(s.colour().heavy_compression, 0.03, 1e-12);
  EXPECT_NEAR(s.colour().heavy_mach, s.disc.mach * std::sqrt(1.476), 1e-12);
  EXPECT_NEAR(s.colour().setup.rho_r, 1.476, 1e-12);
  EXPECT_GE(0.5 + 3 * s.colour().setup.nu_b, 0.505);
  ASSERT_TRUE(s.colour().setup.grains.has_value());
  EXPECT_NEAR(s.colour().setup.grains->mu_i.rho_p, 1.476 / 0.6, 1e-12);
  EXPECT_NE(scene_error({"scene.kind=incline", "scene.incline_deg=40"}).find("accelerates for ever"),
            std::string::npos);
  const std::string nu = scene_error({"material.model=newtonian", "material.nu=1e-9"});
  std::printf("%s\n", nu.c_str());
  EXPECT_NE(nu.find("raise nu_min"), std::string::npos) << nu;
  EXPECT_EQ(scene_error({}), "");
}

TEST(Scene, SegmentHeightFillsTheRequestedFraction) {
  EXPECT_NEAR(segment_height(0.5, 1.0), 1.0, 1e-12);
  EXPECT_NEAR(segment_height(1.0, 1.0), 2.0, 1e-9);
  // Fill 0.3: the segment of height h has area 0.3 pi R^2 (h = 0.7435 R).
  const double h = segment_height(0.3, 2.0);
  const double area = 4.0 * std::acos((2.0 - h) / 2.0) - (2.0 - h) * std::sqrt(4.0 * h - h * h);
  EXPECT_NEAR(area / (3.14159265358979 * 4.0), 0.3, 1e-10);
}

}  // namespace
}  // namespace lbm
