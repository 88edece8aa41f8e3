// D3Q19 velocity set: the moment identities every formula in collision/ relies on.
#include <gtest/gtest.h>

#include <cmath>

#include "lbm/collision/equilibrium.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {
namespace {
using L = D3Q19;

TEST(D3Q19, WeightsAndIsotropy) {
  double w = 0, c2[3][3] = {}, c4xxyy = 0, c4xxxx = 0;
  for (int i = 0; i < L::Q; ++i) {
    w += L::w[i];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) c2[a][b] += L::w[i] * L::c[i][a] * L::c[i][b];
    c4xxyy += L::w[i] * L::c[i][0] * L::c[i][0] * L::c[i][1] * L::c[i][1];
    c4xxxx += L::w[i] * std::pow(L::c[i][0], 4);
  }
  EXPECT_NEAR(w, 1.0, 1e-15) << "sum of weights " << w;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(c2[a][b], a == b ? L::cs2 : 0.0, 1e-15) << "second moment " << a << b;
  EXPECT_NEAR(c4xxyy, L::cs2 * L::cs2, 1e-15) << "fourth moment xxyy";
  EXPECT_NEAR(c4xxxx, 3 * L::cs2 * L::cs2, 1e-15) << "fourth moment xxxx";
}

TEST(D3Q19, OppositesArePairs) {
  for (int i = 0; i < L::Q; ++i) {
    const int o = L::opposite(i);
    EXPECT_EQ(L::opposite(o), i);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(L::c[o][a], -L::c[i][a]) << "direction " << i;
    EXPECT_EQ(L::w[o], L::w[i]);
  }
}

TEST(D3Q19, ShiftedEquilibriumMoments) {
  const double rho = 1.03, ux = 0.02, uy = -0.01, uz = 0.005, usq = ux * ux + uy * uy + uz * uz;
  double m0 = 0, mx = 0, pxy = 0, pxx = 0;
  for (int i = 0; i < L::Q; ++i) {
    const double g = equilibrium_shifted<double>(i, rho - 1, rho, ux, uy, uz, usq);
    m0 += g, mx += g * L::c[i][0], pxy += g * L::c[i][0] * L::c[i][1], pxx += g * L::c[i][0] * L::c[i][0];
  }
  EXPECT_NEAR(m0, rho - 1, 1e-15);
  EXPECT_NEAR(mx, rho * ux, 1e-15);
  EXPECT_NEAR(pxy, rho * ux * uy, 1e-15);
  EXPECT_NEAR(pxx + L::cs2, rho * L::cs2 + rho * ux * ux, 1e-15);  // the shift carries c_s^2 rho_0
}

}  // namespace
}  // namespace lbm
