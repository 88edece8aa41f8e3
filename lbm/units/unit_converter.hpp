/// \brief SI <-> lattice conversion. Lattice units live only inside the solver: dx = dt = 1 and
/// the reference density rho_0 = 1 stands for the bulk density of the material. A conversion is
/// fixed by (dx, dt, rho_0) in SI; their choice is units/discretisation.hpp.
#pragma once

namespace lbm {

/// The relaxation time of a lattice viscosity, and back: nu = c_s^2 (tau - 1/2), c_s^2 = 1/3
/// (lattice units).
constexpr double tau_from_nu(double nu_lattice) { return 0.5 + 3.0 * nu_lattice; }
constexpr double nu_from_tau(double tau) { return (tau - 0.5) / 3.0; }

struct UnitConverter {
  double dx = 1, dt = 1, rho0 = 1;  ///< m, s, kg/m^3

  double length_to_lattice(double l) const { return l / dx; }
  double time_to_lattice(double t) const { return t / dt; }
  double velocity_to_lattice(double u) const { return u * dt / dx; }
  double velocity_to_si(double u) const { return u * dx / dt; }
  double viscosity_to_lattice(double nu) const { return nu * dt / (dx * dx); }
  double viscosity_to_si(double nu) const { return nu * dx * dx / dt; }
  double acceleration_to_lattice(double a) const { return a * dt * dt / dx; }
  /// Pressure and stress: rho0 dx^2 / dt^2 per lattice unit.
  double pressure_to_lattice(double p) const { return p * dt * dt / (rho0 * dx * dx); }
  double pressure_to_si(double p) const { return p * rho0 * dx * dx / (dt * dt); }
  double shear_rate_to_si(double g) const { return g / dt; }
  double shear_rate_to_lattice(double g) const { return g * dt; }
};

}  // namespace lbm
