/// \brief Newtonian fluid: constant kinematic viscosity, tau = 1/2 + 3 nu.
#pragma once

#include "lbm/core/types.hpp"
#include "lbm/rheology/relaxation.hpp"

namespace lbm {

struct Newtonian {
  static constexpr const char* name = "newtonian";
  double nu = 1.0 / 6.0;  ///< lattice units

  template <class T>
  LBM_INLINE T tau(index_t, const CellStress<T>&, T) const {
    return T(tau_from_nu(nu));
  }
};

}  // namespace lbm
