/// \brief Walls described by signed-distance functions (positive in the fluid, negative in the
/// solid), each with the velocity of its surface. Used once at set-up to flag wall cells and to
/// find the wall distance q of every boundary link; never inside the time loop.
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include "lbm/core/types.hpp"

namespace lbm {

struct WallSurface {
  std::function<double(const Vec3&)> sdf;     ///< lattice units, > 0 in the fluid
  std::function<Vec3(const Vec3&)> velocity;  ///< wall velocity at a surface point, lattice units
};

using Walls = std::vector<WallSurface>;

inline Vec3 zero_velocity(const Vec3&) { return Vec3::Zero(); }

/// Half-space n.(x - p) > 0 is fluid.
inline WallSurface plane_wall(const Vec3& point, const Vec3& normal_into_fluid,
                              std::function<Vec3(const Vec3&)> velocity = zero_velocity) {
  const Vec3 n = normal_into_fluid.normalized();
  return {[=](const Vec3& x) { return n.dot(x - point); }, std::move(velocity)};
}

/// Solid-body rotation about the axis through `centre` along z: u = omega e_z x (x - centre).
inline std::function<Vec3(const Vec3&)> rotating_about_z(const Vec3& centre, double omega) {
  return [=](const Vec3& x) {
    const Vec3 r = x - centre;
    return Vec3(-omega * r.y(), omega * r.x(), 0.0);
  };
}

/// The inside of a cylinder with axis along z (radius R) is fluid: a drum wall.
inline WallSurface cylinder_inner_wall(const Vec3& centre, double radius,
                                       std::function<Vec3(const Vec3&)> velocity = zero_velocity) {
  return {[=](const Vec3& x) { return radius - std::hypot(x.x() - centre.x(), x.y() - centre.y()); },
          std::move(velocity)};
}

/// The outside of a cylinder with axis along z (radius R) is fluid: a rotor or an inner cylinder.
inline WallSurface cylinder_outer_wall(const Vec3& centre, double radius,
                                       std::function<Vec3(const Vec3&)> velocity = zero_velocity) {
  return {[=](const Vec3& x) { return std::hypot(x.x() - centre.x(), x.y() - centre.y()) - radius; },
          std::move(velocity)};
}

}  // namespace lbm
