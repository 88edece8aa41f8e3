/// \brief Collision operators: TRT with a fixed magic parameter (default 3/16) and BGK.
///
/// TRT (Ginzburg, Verhaeghe & d'Humieres, Commun. Comput. Phys. 3 (2008) 427) relaxes the even
/// part of f with omega+ = 1/tau+ (which sets the viscosity, nu = c_s^2 (tau+ - 1/2)) and the odd
/// part with omega- chosen so that Lambda = (tau+ - 1/2)(tau- - 1/2) stays fixed. Steady
/// solutions, the bounce-back wall position included, then do not depend on the viscosity: this
/// is what a cell-local tau spanning 0.5..1e4 needs. Lambda = 3/16 makes half-way bounce-back
/// exact for Poiseuille flow. BGK (omega- = omega+) is kept for comparison only: its wall
/// position moves with tau.
#pragma once

#include "lbm/core/types.hpp"

namespace lbm {

struct TRT {
  static constexpr const char* name = "trt";
  double magic = 3.0 / 16.0;  ///< Lambda = (tau+ - 1/2)(tau- - 1/2)
  /// omega- from omega+: 1 / tau- with tau- = 1/2 + Lambda / (tau+ - 1/2) and tau+ = 1 / omega+,
  /// i.e. 2 (2 - omega+) / (2 - omega+ + 4 Lambda omega+): one division.
  template <class T>
  LBM_INLINE T omega_minus(T omega_plus) const {
    const T a = T(2) - omega_plus;
    return T(2) * a / (a + T(4 * magic) * omega_plus);
  }
};

struct BGK {
  static constexpr const char* name = "bgk";
  template <class T>
  LBM_INLINE T omega_minus(T omega_plus) const {
    return omega_plus;
  }
};

}  // namespace lbm
