/// \brief The numerical bounds on a cell's relaxation: tau_min (nu_min), tau_max (nu_max) and the
/// pressure floor P_min. None of them is a material constant; the cells that sit on each bound
/// are counted every step, because in a drum the quasi-static bed lives at tau_max.
#pragma once

#include <cstdint>

namespace lbm {

struct RelaxationBounds {
  double tau_min = 0.5 + 1e-6;
  double tau_max = 1e6;
  double p_min = 1e-12;  ///< lattice pressure floor in mu(I) and I (must be > 0)
};

/// Cells clipped in the last step.
struct ClipCounts {
  std::int64_t at_min = 0;     ///< tau raised to tau_min
  std::int64_t at_max = 0;     ///< tau lowered to tau_max (yielded but slower than nu_max allows)
  std::int64_t unyielded = 0;  ///< below yield: tau_max by definition (a subset of at_max)
  std::int64_t updated = 0;    ///< cells collided
  double fraction_min() const { return updated ? double(at_min) / double(updated) : 0.0; }
  double fraction_max() const { return updated ? double(at_max) / double(updated) : 0.0; }
};

}  // namespace lbm
