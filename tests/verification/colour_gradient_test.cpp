// The colour-gradient two-phase model (solver/colour_gradient_solver.hpp) against exact solutions:
// layered Poiseuille and Couette flow at viscosity ratios 10 and 100 and density ratios 1 and 10
// (the piecewise profile), and a static droplet (the Laplace law for three radii, the spurious
// currents; a heavy drop and a light bubble at density ratio 10); a Rayleigh-Taylor instability
// at density ratio 10; each colour's mass kept to round-off (1e-10, in double and in float); the
// recolouring and the harmonic viscosity as units.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "lbm/colour_gradient/phase_field.hpp"
#include "lbm/colour_gradient/recolouring.hpp"
#include "lbm/solver/colour_gradient_solver.hpp"
#include "lbm/verification/exact_solutions.hpp"

namespace lbm {
namespace {

using L = D3Q19;

TEST(Recolouring, KeepsEachColourAndEveryDirectionsTotal) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.1);
  for (int trial = 0; trial < 100; ++trial) {
    double f[L::Q], r[L::Q], b[L::Q];
    for (double& v : f) v = u(rng);
    double rho = 0;
    for (double v : f) rho += v;
    const double rho_r = rho * u(rng) * 10, rho_b = rho - rho_r;
    const std::array<double, 3> grad{u(rng) - 0.05, u(rng) - 0.05, u(rng) - 0.05};
    colour::recolour(f, rho_r, rho_b, grad, 0.7, 1.0, r, b);
    double sr = 0, sb = 0;
    for (int i = 0; i < L::Q; ++i) {
      EXPECT_NEAR(r[i] + b[i], f[i], 1e-15);
      sr += r[i], sb += b[i];
    }
    EXPECT_NEAR(sr, rho_r, 1e-14);
    EXPECT_NEAR(sb, rho_b, 1e-14);
    // The separating term moves R along +grad phi: more R populations point up the gradient.
    double flux = 0;
    for (int i = 0; i < L::Q; ++i)
      flux += (r[i] - rho_r / rho * f[i]) * (L::c[i][0] * grad[0] + L::c[i][1] * grad[1] + L::c[i][2] * grad[2]);
    EXPECT_GT(flux, 0.0);
  }
}

TEST(Recolouring, HarmonicViscosityKeepsTheBulkValues) {
  EXPECT_DOUBLE_EQ(colour::harmonic_viscosity(1.0, 0.01, 1.0), 0.01);
  EXPECT_DOUBLE_EQ(colour::harmonic_viscosity(-1.0, 0.01, 1.0), 1.0);
  EXPECT_NEAR(colour::harmonic_viscosity(0.0, 0.01, 1.0), 2.0 / (1 / 0.01 + 1 / 1.0), 1e-15);
  // Density ratio: the dynamic viscosities mu_k = rho_k0 nu_k are interpolated, over rho at phi.
  EXPECT_DOUBLE_EQ(colour::harmonic_viscosity(1.0, 0.01, 1.0, 10.0, 1.0), 0.01);
  EXPECT_DOUBLE_EQ(colour::harmonic_viscosity(-1.0, 0.01, 1.0, 10.0, 1.0), 1.0);
  EXPECT_NEAR(colour::harmonic_viscosity(0.0, 0.01, 1.0, 10.0, 1.0), 2.0 / (1 / 0.1 + 1 / 1.0) / 5.5, 1e-15);
  EXPECT_DOUBLE_EQ(colour::order_parameter(10.0, 0.0, 10.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(colour::order_parameter(5.0, 0.5, 10.0, 1.0), 0.0);
}

struct ChannelResult {
  double l2, bulk_max, interface_max;
  std::array<double, 2> drift;
};

/// H cells between half-way walls at s = 0 and s = H (s = y - 1/2); fluid B (rest density gamma)
/// below the middle, R (density 1, dynamic viscosity `ratio` times lower) above. Run until the profile changes by less
/// than 1e-8 of its largest value over 2000 steps (1e-5 in float); errors relative to the largest exact speed: l2, and
/// the largest in the bulk (|phi| > 0.99) and over all cells.
template <Real T>
ChannelResult layered_channel(int H, double ratio, bool couette, double gamma = 1) {
  ColourGradientSetup s;
  s.grid = {1, H + 2, 1};
  // TRT: the steady state does not depend on tau; the larger nu_B shortens the run.
  s.rho_b = gamma, s.rho_r = 1;
  s.nu_b = 1.5, s.nu_r = 1.5 * gamma / ratio;
  const double U = 0.01, G = couette ? 0.0 : 1e-6;
  s.force_density = {G, 0, 0};
  s.walls.push_back(plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0)));
  s.walls.push_back(
      plane_wall(Vec3(0, H + 0.5, 0), Vec3(0, -1, 0), [&](const Vec3&) { return Vec3(couette ? U : 0.0, 0, 0); }));
  ColourGradientSolver<T> cg(s);
  const double a = H / 2.0;
  cg.initialise([&](int, int y, int) {
    const double phi = std::tanh((y - 0.5 - a) / 2.0);
    return ColourCell{(1 + phi) / 2, gamma * (1 - phi) / 2, 0, 0, 0};
  });
  const exact::LayeredChannel ex{double(H), a, gamma * s.nu_b, s.nu_r, G, couette ? U : 0.0};
  const auto m0 = cg.masses();
  std::vector<double> prev(std::size_t(H + 2), 0.0);
  for (long steps = 0;; steps += 2000) {
    for (int t = 0; t < 2000; ++t) cg.step();
    double change = 0, top = 1e-300;
    for (int y = 1; y <= H; ++y) {
      const double u = cg.cell(0, y, 0).ux;
      change = std::max(change, std::abs(u - prev[std::size_t(y)]));
      top = std::max(top, std::abs(u));
      prev[std::size_t(y)] = u;
    }
    if (change < (sizeof(T) == 8 ? 1e-8 : 1e-5) * top) break;
    if (steps > 2000000) {
      ADD_FAILURE() << "no steady state after " << steps << " steps";
      break;
    }
  }
  double umax = 0, e2 = 0, n2 = 0, bulk = 0, all = 0;
  for (int y = 1; y <= H; ++y) {
    const double ue = ex.velocity(y - 0.5), e = std::abs(cg.cell(0, y, 0).ux - ue);
    umax = std::max(umax, std::abs(ue));
    e2 += e * e, n2 += ue * ue, all = std::max(all, e);
    if (std::abs(cg.phi(0, y, 0)) > 0.99) bulk = std::max(bulk, e);
  }
  const auto m1 = cg.masses();
  return {std::sqrt(e2 / n2), bulk / umax, all / umax, {m1[0] / m0[0] - 1, m1[1] / m0[1] - 1}};
}

template <Real T = double>
void expect_layered(bool couette, double ratio, double gamma = 1) {
  const ChannelResult r = layered_channel<T>(128, ratio, couette, gamma);
  std::printf(
      "%s: layered %s, viscosity ratio %g, density ratio %g, 128 cells: l2 error %.3e, bulk max %.3e, max %.3e "
      "(in the interface); mass drift R %.1e B %.1e\n",
      precision_name<T>(), couette ? "Couette" : "Poiseuille", ratio, gamma, r.l2, r.bulk_max, r.interface_max,
      r.drift[0], r.drift[1]);
  EXPECT_LT(r.l2, 0.01);
  EXPECT_LT(r.bulk_max, 0.01);
  // The diffuse interface (4-5 cells) smooths the kink: the largest error sits there.
  EXPECT_LT(r.interface_max, 0.03);
  // Float too: the solver gives each cell's rounding of its rest populations back at the next
  // step; without that, the roundings of a steady state add up (1e-5 over these 500 000 steps).
  const double drift = 1e-10;
  EXPECT_LT(std::abs(r.drift[0]), drift);
  EXPECT_LT(std::abs(r.drift[1]), drift);
}

TEST(ColourGradient, LayeredPoiseuilleViscosityRatio10) { expect_layered(false, 10); }
TEST(ColourGradient, LayeredPoiseuilleViscosityRatio10Float) { expect_layered<float>(false, 10); }
TEST(ColourGradient, LayeredPoiseuilleViscosityRatio100) { expect_layered(false, 100); }
TEST(ColourGradient, LayeredCouetteViscosityRatio10) { expect_layered(true, 10); }
TEST(ColourGradient, LayeredCouetteViscosityRatio100) { expect_layered(true, 100); }
// Density ratio 10: the heavy fluid B is also the more viscous (dynamic viscosity).
TEST(ColourGradient, LayeredPoiseuilleViscosityRatio10DensityRatio10) { expect_layered(false, 10, 10); }
TEST(ColourGradient, LayeredPoiseuilleViscosityRatio100DensityRatio10) { expect_layered(false, 100, 10); }
TEST(ColourGradient, LayeredCouetteViscosityRatio10DensityRatio10) { expect_layered(true, 10, 10); }
TEST(ColourGradient, LayeredCouetteViscosityRatio100DensityRatio10) { expect_layered(true, 100, 10); }
// Equal dynamic viscosities: the Couette profile is one straight line whatever the densities, so
// any error is the density jump's own.
TEST(ColourGradient, LayeredCouetteViscosityRatio1DensityRatio10) { expect_layered(true, 1, 10); }

/// An R droplet of radius r0 in B, in a periodic box of 2 r0 + 12 cells, at rest for 1500 steps.
struct Droplet {
  double radius, dp, laplace, spurious;
  std::array<double, 2> drift;
};

template <Real T>
Droplet static_droplet(double r0, double sigma, double rho_r = 1, double rho_b = 1) {
  const int n = int(2 * r0) + 12;
  ColourGradientSetup s;
  s.grid = {n, n, n};
  s.sigma = sigma;
  s.rho_r = rho_r, s.rho_b = rho_b;
  ColourGradientSolver<T> cg(s);
  const double c = (n - 1) / 2.0;
  auto radius = [c](int x, int y, int z) {
    return std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
  };
  cg.initialise([&](int x, int y, int z) {
    const double phi = -std::tanh((radius(x, y, z) - r0) / 2.0);
    return ColourCell{rho_r * (1 + phi) / 2, rho_b * (1 - phi) / 2, 0, 0, 0};
  });
  const auto m0 = cg.masses();
  for (int t = 0; t < 1500; ++t) cg.step();
  const auto m1 = cg.masses();
  // The radius where phi = 0: a straight line fitted to phi(r) over the interface cells.
  double sr = 0, sp = 0, srr = 0, srp = 0, k = 0, p_in = 0, n_in = 0, p_out = 0, n_out = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double r = radius(x, y, z), phi = cg.phi(x, y, z);
        const double p = cg.pressure(x, y, z);
        if (std::abs(phi) < 0.5) sr += r, sp += phi, srr += r * r, srp += r * phi, ++k;
        if (r < r0 - 4) p_in += p, ++n_in;
        if (r > r0 + 5) p_out += p, ++n_out;
      }
  const double slope = (k * srp - sr * sp) / (k * srr - sr * sr), intercept = (sp - slope * sr) / k;
  const double R = -intercept / slope;
  return {R, p_in / n_in - p_out / n_out, 2 * sigma / R, cg.max_speed(), {m1[0] / m0[0] - 1, m1[1] / m0[1] - 1}};
}

template <Real T>
void expect_laplace(std::initializer_list<double> radii, double rho_r = 1, double rho_b = 1) {
  const double sigma = 5e-3, drift = 1e-10;
  for (double r0 : radii) {
    const Droplet d = static_droplet<T>(r0, sigma, rho_r, rho_b);
    const double err = d.dp / d.laplace - 1;
    std::printf(
        "%s: droplet r = %.3f, density %g in %g: dp %.5e, 2 sigma / r %.5e, error %+.2f %%, spurious velocity "
        "%.2e, mass drift R %.1e B %.1e\n",
        precision_name<T>(), d.radius, rho_r, rho_b, d.dp, d.laplace, 100 * err, d.spurious, d.drift[0], d.drift[1]);
    EXPECT_LT(std::abs(err), 0.03) << "r0 " << r0;
    EXPECT_LT(d.spurious, 1e-4);
    EXPECT_LT(std::abs(d.drift[0]), drift);
    EXPECT_LT(std::abs(d.drift[1]), drift);
  }
}

// One test per radius, so that ctest -j runs them side by side.
TEST(ColourGradient, StaticDropletFollowsTheLaplaceLawRadius10) { expect_laplace<double>({10.0}); }
TEST(ColourGradient, StaticDropletFollowsTheLaplaceLawRadius13) { expect_laplace<double>({13.0}); }
TEST(ColourGradient, StaticDropletFollowsTheLaplaceLawRadius16) { expect_laplace<double>({16.0}); }
TEST(ColourGradient, StaticDropletFollowsTheLaplaceLawFloat) { expect_laplace<float>({10.0}); }
// Density ratio 10: the pressure is sum_k rho_k c_k^2, balanced across the interface at rest.
TEST(ColourGradient, StaticHeavyDropDensityRatio10) { expect_laplace<double>({10.0}, 10, 1); }
TEST(ColourGradient, StaticLightBubbleDensityRatio10) { expect_laplace<double>({10.0}, 1, 10); }

/// Rayleigh-Taylor instability at density ratio 10 (Atwood number 9/11): a heavy R layer over a
/// light B layer in a box W x 4W between no-slip walls, periodic in x, the interface perturbed by
/// one cell times cos(2 pi x / W), Re = W sqrt(W g) / nu = 256 (nu the same in both), the fluid
/// in hydrostatic balance at the start. Run to t* = t sqrt(g / W) = 3, well into the nonlinear
/// stage (spike and bubble, the spike falling faster). Checked: no blow-up, each colour's mass to
/// 1e-10, and the growth rate of the linear stage (t* = 0.5 to 1, k a from 0.16 to 0.38) against the viscous linear
/// theory for a sharp interface (Chandrasekhar 1961, equal kinematic viscosities, approximated as
/// sqrt(A k g + nu^2 k^4) - nu k^2): a diffuse interface of thickness L grows more slowly, by about
/// 1 / sqrt(1 + k L) (Duff, Harlow & Hirt, Phys. Fluids 5 (1962) 417), about 0.85 here.
TEST(ColourGradient, RayleighTaylorDensityRatio10StaysStable) {
  const int W = 64, H = 4 * W;
  const double gamma = 10, g = 1e-5, Re = 256, a0 = 1;
  ColourGradientSetup s;
  s.grid = {W, H + 2, 1};
  s.rho_r = gamma, s.rho_b = 1;
  const double nu = W * std::sqrt(W * g) / Re;
  s.nu_r = s.nu_b = nu;
  s.gravity = {0, -g, 0};
  s.walls.push_back(plane_wall(Vec3(0, 0.5, 0), Vec3(0, 1, 0)));
  s.walls.push_back(plane_wall(Vec3(0, H + 0.5, 0), Vec3(0, -1, 0)));
  ColourGradientSolver<double> cg(s);
  const double y0 = 0.5 + H / 2.0, k = 2 * std::numbers::pi / W;
  const auto shares = [&](int x, int y) {
    const double phi = std::tanh((y - y0 - a0 * std::cos(k * (x + 0.5 - W / 2.0))) / 2.0);
    return std::array<double, 2>{(1 + phi) / 2, (1 - phi) / 2};
  };
  // Hydrostatic pressure, integrated down each column from p = 1/3 under the top wall.
  std::vector<std::vector<double>> p;
  for (int x = 0; x < W; ++x)
    p.push_back(cg.density().hydrostatic_column(H, 1.0 / 3, g, [&](int y) { return shares(x, y)[0]; }));
  cg.initialise([&](int x, int y, int) {
    const auto rho = cg.density().densities_at(shares(x, y)[0], p[std::size_t(x)][std::size_t(y)]);
    return ColourCell{rho[0], rho[1], 0, 0, 0};
  });
  // The phi = 0 crossing of every column: the half peak-to-peak amplitude, the highest point
  // (the bubble of light fluid) and the lowest (the spike of heavy fluid), from y0.
  const auto interface = [&] {
    double lo = 1e9, hi = -1e9;
    for (int x = 0; x < W; ++x)
      for (int y = 1; y < H; ++y) {
        const double a = cg.phi(x, y, 0), b = cg.phi(x, y + 1, 0);
        if (a < 0 && b >= 0) {
          const double yc = y + a / (a - b);
          lo = std::min(lo, yc), hi = std::max(hi, yc);
          break;
        }
      }
    return std::array<double, 3>{(hi - lo) / 2, hi - y0, lo - y0};
  };
  const auto m0 = cg.masses();
  const double T0 = std::sqrt(W / g), A = (gamma - 1) / (gamma + 1);
  const double theory = std::sqrt(A * k * g + nu * nu * std::pow(k, 4)) - nu * k * k;
  double amp_early = 0, amp_late = 0, top_speed = 0;
  const long t1 = std::lround(0.5 * T0), t2 = std::lround(1.0 * T0), end = std::lround(3 * T0);
  for (long t = 1; t <= end; ++t) {
    cg.step();
    if (t == t1) amp_early = interface()[0];
    if (t == t2) amp_late = interface()[0];
    if (t % 100 == 0) {
      top_speed = std::max(top_speed, cg.max_speed());
      ASSERT_TRUE(cg.max_speed() < 0.1) << "unstable at step " << t << ": |u| " << cg.max_speed();
    }
  }
  const auto [amp, bubble, spike] = interface();
  const auto m1 = cg.masses();
  const double rate = std::log(amp_late / amp_early) / double(t2 - t1);
  std::printf(
      "Rayleigh-Taylor, density ratio %g, Re %g, W %d: linear growth rate %.4e against %.4e (sharp viscous theory), "
      "ratio %.3f; at t* = 3 bubble %+.3f W, spike %+.3f W, largest |u| %.3e; mass drift R %.1e B %.1e\n",
      gamma, Re, W, rate, theory, rate / theory, bubble / W, spike / W, top_speed, m1[0] / m0[0] - 1,
      m1[1] / m0[1] - 1);
  EXPECT_GT(rate / theory, 0.75);
  EXPECT_LT(rate / theory, 1.0);
  // The nonlinear stage at a high Atwood number: the heavy spike falls further than the light
  // bubble rises, and both have moved far from the one-cell start.
  EXPECT_LT(spike, -2 * bubble);
  EXPECT_GT(bubble, 0.2 * W);
  EXPECT_LT(std::abs(m1[0] / m0[0] - 1), 1e-10);
  EXPECT_LT(std::abs(m1[1] / m0[1] - 1), 1e-10);
}

}  // namespace
}  // namespace lbm
