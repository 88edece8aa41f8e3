/// \brief A prescribed viscosity per cell (layered fluids, verification of viscosity jumps).
#pragma once

#include <vector>

#include "lbm/core/types.hpp"
#include "lbm/rheology/relaxation.hpp"

namespace lbm {

struct ViscosityField {
  static constexpr const char* name = "viscosity_field";
  const std::vector<double>* tau_of_cell = nullptr;  ///< tau per cell, lattice units

  template <class T>
  LBM_INLINE T tau(index_t n, const CellStress<T>&, T) const {
    return T((*tau_of_cell)[std::size_t(n)]);
  }
};

}  // namespace lbm
