#include "lbm/verification/exact_solutions.hpp"

#include <cmath>
#include <numbers>

namespace lbm::exact {

double poiseuille(double y, double h, double g, double nu) { return g * (h * h - y * y) / (2.0 * nu); }

double LayeredChannel::velocity(double s) const {
  // u1 = -G s^2 / (2 mu1) + c1 s;  u2 = -G s^2 / (2 mu2) + c2 s + c3, with mu1 c1 = mu2 c2 (the
  // stress), u1(a) = u2(a) and u2(h) = u_top.
  const double c1 = (u_top + G * (h * h - a * a) / (2 * mu2) + G * a * a / (2 * mu1)) / (a + mu1 / mu2 * (h - a));
  const double c2 = mu1 / mu2 * c1, c3 = u_top + G * h * h / (2 * mu2) - c2 * h;
  return s < a ? -G * s * s / (2 * mu1) + c1 * s : -G * s * s / (2 * mu2) + c2 * s + c3;
}

double BinghamPoiseuille::plug_velocity() const {
  const double y0 = plug_half_width();
  return y0 >= h ? 0.0 : G * (h - y0) * (h - y0) / (2.0 * mu_p);
}

double BinghamPoiseuille::velocity(double y) const {
  const double y0 = plug_half_width(), ay = std::abs(y);
  if (y0 >= h) return 0.0;
  if (ay <= y0) return plug_velocity();
  return G * (h * h - ay * ay) / (2.0 * mu_p) - tau_y / mu_p * (h - ay);
}

double TaylorCouette::A() const { return (omega2 * r2 * r2 - omega1 * r1 * r1) / (r2 * r2 - r1 * r1); }
double TaylorCouette::B() const { return (omega1 - omega2) * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1); }

std::vector<double> bessel_j1_zeros(int n) {
  std::vector<double> zeros;
  for (int k = 1; k <= n; ++k) {
    double x = (k + 0.25) * std::numbers::pi;  // McMahon's first term
    for (int it = 0; it < 100; ++it) {
      const double j1 = std::cyl_bessel_j(1.0, x);
      const double dj1 = std::cyl_bessel_j(0.0, x) - j1 / x;
      const double dx = j1 / dj1;
      x -= dx;
      if (std::abs(dx) < 1e-15 * x) break;
    }
    zeros.push_back(x);
  }
  return zeros;
}

double SpinUp::u_theta(double r, double t) const {
  static thread_local std::vector<double> zeros;
  if (int(zeros.size()) < terms) zeros = bessel_j1_zeros(terms);
  double sum = 0.0;
  for (int k = 0; k < terms; ++k) {
    const double l = zeros[std::size_t(k)];
    const double decay = std::exp(-l * l * nu * t / (radius * radius));
    if (decay < 1e-300) break;
    sum += std::cyl_bessel_j(1.0, l * r / radius) / (l * std::cyl_bessel_j(0.0, l)) * decay;
  }
  return omega * r + 2.0 * omega * radius * sum;
}

double mu_of_I(double I, double mu_s, double mu_m, double I0) {
  return I > 0 ? mu_s + (mu_m - mu_s) / (1.0 + I0 / I) : mu_s;
}

double I_of_mu(double m, double mu_s, double mu_m, double I0) { return I0 * (m - mu_s) / (mu_m - m); }

}  // namespace lbm::exact
