/// \brief The numerical bounds on a cell's relaxation: tau_min (nu_min), tau_max (nu_max) and the
/// pressure floor P_min. None of them is a material constant; the cells that sit on each bound
/// are counted every step, because in a drum the quasi-static bed lives at tau_max.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "lbm/core/types.hpp"

namespace lbm {

struct RelaxationBounds {
  double tau_min = 0.5 + 1e-6;
  double tau_max = 1e6;
  double p_min = 1e-12;  ///< lattice pressure floor in mu(I) and I (must be > 0)
};

/// tau kept in [tau_min, tau_max]; clip says which bound it took: 0 none, 1 tau_min, 2 tau_max
/// (yielded but slower than nu_max allows), 3 tau_max because unyielded (+infinity).
template <class T>
LBM_INLINE T clip_tau(T tau, T tau_min, T tau_max, int& clip) {
  clip = 0;
  if (!(tau <= tau_max)) {  // also catches +inf (unyielded)
    clip = std::isinf(tau) ? 3 : 2;
    return tau_max;
  }
  if (tau < tau_min) {
    clip = 1;
    return tau_min;
  }
  return tau;
}

/// An integer as wide as T (the clip code in the kernels' vectorised cell loop): a 32-bit integer
/// beside doubles makes GCC vectorise the whole loop for the integer's lanes, two half-width
/// registers per double (docs/performance.md).
template <class T>
using LaneInt = std::conditional_t<sizeof(T) == 8, std::int64_t, std::int32_t>;

/// The same bounds on omega = 1/tau (the collision's form): omega kept in [omega_min, omega_max]
/// = [1/tau_max, 1/tau_min], with the same codes (an unyielded cell has omega 0; NaN takes code 2).
template <class T, class Code>
LBM_INLINE T clip_omega(T omega, T omega_min, T omega_max, Code& clip) {
  clip = 0;
  if (!(omega >= omega_min)) {
    clip = omega == T(0) ? 3 : 2;
    return omega_min;
  }
  if (omega > omega_max) {
    clip = 1;
    return omega_max;
  }
  return omega;
}

/// Cells clipped in the last step.
struct ClipCounts {
  std::int64_t at_min = 0;     ///< tau raised to tau_min
  std::int64_t at_max = 0;     ///< tau lowered to tau_max (yielded but slower than nu_max allows)
  std::int64_t unyielded = 0;  ///< below yield: tau_max by definition (a subset of at_max)
  std::int64_t updated = 0;    ///< cells collided
  std::int64_t ill_posed = 0;  ///< not clipped, inertial number outside the law's well-posed range
  double fraction_min() const { return updated ? double(at_min) / double(updated) : 0.0; }
  double fraction_max() const { return updated ? double(at_max) / double(updated) : 0.0; }
  double fraction_ill_posed() const { return updated ? double(ill_posed) / double(updated) : 0.0; }
};

}  // namespace lbm
