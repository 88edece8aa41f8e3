// The SI <-> lattice converter, the discretisation and its bounds, and the start-up refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lbm/core/error.hpp"
#include "lbm/units/discretisation.hpp"

namespace lbm {
namespace {

TEST(Units, RoundTrips) {
  const UnitConverter u{1.09e-3, 9.6e-5, 1476.0};
  EXPECT_NEAR(u.velocity_to_si(u.velocity_to_lattice(0.33)), 0.33, 1e-15);
  EXPECT_NEAR(u.viscosity_to_si(u.viscosity_to_lattice(2e-3)), 2e-3, 1e-17);
  EXPECT_NEAR(u.pressure_to_si(u.pressure_to_lattice(1234.5)), 1234.5, 1e-9);
  EXPECT_NEAR(u.shear_rate_to_si(u.shear_rate_to_lattice(17.0)), 17.0, 1e-12);
}

TEST(Units, TimeStepFromCompressibilityBudget) {
  // D = 0.218 m, N = 200, eps = 0.05 gives dt = 9.6e-5 s and g_lat = 8.3e-5.
  DiscretisationRequest r;
  r.length = 0.218, r.cells = 200, r.height = 0.218, r.compressibility = 0.05, r.u_max = 0.033;
  const Discretisation d = derive_discretisation(r);
  EXPECT_NEAR(d.units.dt, 1.09e-3 * std::sqrt(0.05 / (3 * 9.81 * 0.218)), 1e-18) << "dt " << d.units.dt;
  EXPECT_NEAR(d.units.dt, 9.6e-5, 0.05e-5) << "dt " << d.units.dt;
  EXPECT_NEAR(d.g_lat, 8.3e-5, 0.1e-5) << "g_lat " << d.g_lat;
  EXPECT_NEAR(d.hydrostatic_compression, 0.05, 1e-12);
  EXPECT_STREQ(d.dt_limited_by, "compressibility budget");
  EXPECT_NE(d.table().find("Mach"), std::string::npos);
}

TEST(Units, MachLimitsTheTimeStepForFastWalls) {
  DiscretisationRequest r;
  r.length = 0.2, r.cells = 64, r.height = 0.2, r.u_max = 3.7, r.mach_max = 0.1;
  const Discretisation d = derive_discretisation(r);
  EXPECT_STREQ(d.dt_limited_by, "Mach limit");
  EXPECT_NEAR(d.mach, 0.1, 1e-12);
}

TEST(Units, RefusesUnstableTauMinWithTheFix) {
  DiscretisationRequest r;
  r.length = 0.2, r.cells = 32, r.height = 0.2, r.nu_min = 1e-9;
  try {
    derive_discretisation(r);
    FAIL() << "tau_min barely above 1/2 was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("tau_min"), std::string::npos) << m;
    EXPECT_NE(m.find("Fix: raise nu_min"), std::string::npos) << m;
  }
}

TEST(Units, RefusesTauMaxBeyondTheLimit) {
  DiscretisationRequest r;
  r.length = 0.218, r.cells = 200, r.height = 0.218, r.nu_max = 500.0;  // the reference's cap
  EXPECT_THROW(derive_discretisation(r), Error);
  r.tau_max_limit = 1e6;
  EXPECT_NO_THROW(derive_discretisation(r));
}

/// The default drum's discretisation (R = 0.1 m, 64 cells across, omega = 0.3 rad/s).
Discretisation drum_discretisation(double omega = 0.3) {
  DiscretisationRequest r;
  r.length = 0.2, r.cells = 64, r.height = 0.2, r.u_max = omega * 0.1, r.compressibility = 0.03;
  r.froude = omega * omega * 0.1 / 9.81;
  return derive_discretisation(r);
}

GrainBoundsRequest drum_grains(double omega = 0.3) {
  GrainBoundsRequest r;
  r.d = 1.09e-3, r.phi = 0.6, r.bed_depth = 0.2 * 0.3, r.scene_time = 1 / omega, r.creep_time = 1 / omega;
  r.tau_min = 0.5005, r.nu_max = 500;
  return r;
}

std::string refusal_key(const GrainBoundsRequest& r, Discretisation d) {
  try {
    derive_grain_bounds(r, d);
  } catch (const BoundRefusal& e) {
    return e.key;
  }
  return "";
}

TEST(GrainBounds, AutoTauMaxBalancesTheBedsCreepAndItsMaxwellLag) {
  // With tau_max "auto" and a large nu_max, the cap is the window's: creep over the creep time
  // equals the Maxwell lag over the scene's time (docs/cases.md).
  Discretisation d = drum_discretisation();
  const GrainBounds b = derive_grain_bounds(drum_grains(), d);
  EXPECT_NEAR(b.creep_rate_over_omega / b.lag_times_omega, 1.0, 1e-12);
  EXPECT_GT(d.tau_max, d.tau_min);
  EXPECT_DOUBLE_EQ(d.nu_max_lat, nu_from_tau(d.tau_max));
  EXPECT_DOUBLE_EQ(b.nu_effective, d.units.viscosity_to_si(d.nu_max_lat));
  // A nu_max below the window's caps the bed at its own tau.
  GrainBoundsRequest low = drum_grains();
  low.nu_max = 0.5 * b.nu_effective;
  Discretisation d2 = drum_discretisation();
  derive_grain_bounds(low, d2);
  EXPECT_NEAR(d2.tau_max, tau_from_nu(d2.units.viscosity_to_lattice(low.nu_max)), 1e-9);
}

TEST(GrainBounds, RefusesAnEmptyRangeAndACapOnTheFlowingLayer) {
  GrainBoundsRequest r = drum_grains();
  r.tau_max = 0.5004;  // below tau_min
  EXPECT_EQ(refusal_key(r, drum_discretisation()), "numerics.tau_max");
  r = drum_grains();
  // mu(I0) d sqrt(phi g H_p) / (phi I0) is about 1.8e-3 m2/s here: a cap of 1e-3 would slow the layer.
  r.nu_max = 1e-3;
  EXPECT_EQ(refusal_key(r, drum_discretisation()), "material.nu_max");
  r.nu_max = 5e-3;
  EXPECT_EQ(refusal_key(r, drum_discretisation()), "");
}

TEST(GrainBounds, RefusesAFastDrumsWallLayerPastTheCellReynoldsLimitAndItsFixPasses) {
  // Fr = 1.4: the wall speed 1.2 m/s against tau_min 0.5005.
  const double omega = 12;
  GrainBoundsRequest r = drum_grains(omega);
  r.fast_drum = true;
  Discretisation d = drum_discretisation(omega);
  ASSERT_GT(d.u_max_lat / nu_from_tau(r.tau_min), kCellReynoldsLimit);
  std::string accepted;
  try {
    derive_grain_bounds(r, d);
    FAIL() << "a wall layer past the cell Reynolds limit was accepted";
  } catch (const BoundRefusal& e) {
    EXPECT_EQ(e.key, "numerics.tau_min");
    accepted = e.accepted;
  }
  // The accepted value it names runs.
  const std::string tag = "numerics.tau_min = ";
  ASSERT_NE(accepted.find(tag), std::string::npos) << accepted;
  r.tau_min = std::stod(accepted.substr(accepted.find(tag) + tag.size())) + 1e-4;
  EXPECT_EQ(refusal_key(r, drum_discretisation(omega)), "");
  r.explicit_mach = true, r.tau_min = 0.5005;
  EXPECT_EQ(refusal_key(r, drum_discretisation(omega)), "numerics.mach_max");
}

TEST(GrainBounds, ColourGradientFluidTauAndTheGrainsFloor) {
  const UnitConverter u = drum_discretisation().units;
  const double water = 1e-6, oil = 1e-4;
  try {
    check_fluid_tau(u.viscosity_to_lattice(water), water, u);
    FAIL() << "water at 64 cells across was accepted";
  } catch (const BoundRefusal& e) {
    EXPECT_EQ(e.key, "ambient.nu");
    const std::string tag = "at least ";
    const double nu = std::stod(e.accepted.substr(e.accepted.find(tag) + tag.size()));
    EXPECT_NO_THROW(check_fluid_tau(u.viscosity_to_lattice(1.01 * nu), 1.01 * nu, u));
  }
  EXPECT_NO_THROW(check_fluid_tau(u.viscosity_to_lattice(oil), oil, u));
  // The grains, gamma times denser, keep at least the fluid's dynamic viscosity at their floor:
  // gamma nu_r = nu_b there.
  const double nu_b = u.viscosity_to_lattice(oil), gamma = 2.5;
  EXPECT_NEAR(gamma * nu_from_tau(grain_tau_min_in_fluid(0.5005, nu_b, gamma)), nu_b, 1e-15);
  EXPECT_DOUBLE_EQ(grain_tau_min_in_fluid(0.9, nu_b, gamma), 0.9) << "a higher floor stays";
}

}  // namespace
}  // namespace lbm
