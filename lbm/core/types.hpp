/// \brief Basic scalar and index types shared by every module.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>

#include <Eigen/Dense>

/// Forces inlining of the small functions a vectorised cell loop calls (a call in the loop body
/// stops GCC from vectorising it). The sanitizer build (LBM_NO_FORCED_INLINE) leaves the choice to
/// the compiler: the same code, but AddressSanitizer's instrumentation of the fully inlined kernels
/// took minutes per translation unit.
#ifdef LBM_NO_FORCED_INLINE
#define LBM_INLINE inline
#define LBM_INLINE_LAMBDA
#else
#define LBM_INLINE inline __attribute__((always_inline))
/// The same for a lambda: [&](auto i) LBM_INLINE_LAMBDA { ... }.
#define LBM_INLINE_LAMBDA __attribute__((always_inline))
#endif

namespace lbm {

/// Linear cell index into a field (64-bit: boxes beyond 2^31 cells are legal).
using index_t = std::int64_t;

/// Storage/compute precision of the populations: float or double, chosen at compile time.
template <class T>
concept Real = std::same_as<T, float> || std::same_as<T, double>;

/// Geometry is always set up in double precision, whatever the lattice precision.
using Vec3 = Eigen::Vector3d;

template <Real T>
constexpr const char* precision_name() {
  if constexpr (std::same_as<T, float>)
    return "float";
  else
    return "double";
}

}  // namespace lbm
