/// \brief The D3Q19 velocity set: directions, weights, opposites and the lattice sound speed.
///
/// Ordering: 0 is the rest direction; 1..6 are the axis directions and 7..18 the face diagonals,
/// laid out in opposite pairs (i, i+1) for odd i, so that opposite(i) needs no table and the TRT
/// collision can walk pairs without a branch.
#pragma once

#include <array>
#include <type_traits>
#include <utility>

namespace lbm {

struct D3Q19 {
  static constexpr int Q = 19;
  static constexpr int D = 3;
  static constexpr double cs2 = 1.0 / 3.0;
  static constexpr double inv_cs2 = 3.0;

  static constexpr std::array<std::array<int, 3>, Q> c = {{
      {0, 0, 0},                                                                  //
      {1, 0, 0},  {-1, 0, 0},  {0, 1, 0},  {0, -1, 0},  {0, 0, 1},  {0, 0, -1},   //
      {1, 1, 0},  {-1, -1, 0}, {1, -1, 0}, {-1, 1, 0},  {1, 0, 1},  {-1, 0, -1},  //
      {1, 0, -1}, {-1, 0, 1},  {0, 1, 1},  {0, -1, -1}, {0, 1, -1}, {0, -1, 1},   //
  }};

  static constexpr std::array<double, Q> w = {
      1.0 / 3.0,                                                               //
      1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0,  //
      1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0,  //
      1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0,  //
  };

  static constexpr int opposite(int i) { return i == 0 ? 0 : ((i & 1) ? i + 1 : i - 1); }
};

/// fn(std::integral_constant<int, i>) for i = First .. Last - 1 step Step, unrolled by the front end,
/// so that every direction's velocity and weight are compile-time constants in the cell loops
/// (a loop over i there keeps GCC from vectorising the loop over cells).
template <int First, int Last, int Step = 1, class Fn>
inline __attribute__((always_inline)) void unroll(Fn&& fn) {
  if constexpr (First < Last) {
    fn(std::integral_constant<int, First>{});
    unroll<First + Step, Last, Step>(fn);
  }
}

/// c_i . (x, y, z) for a compile-time direction i, with only the nonzero components of c_i: GCC
/// may not drop a 0 * x (x could be NaN or infinite) without -ffast-math, and the zero terms were a
/// third of the collision's arithmetic (docs/performance.md).
template <int I, class T>
inline __attribute__((always_inline)) T dot_c(T x, T y, T z) {
  constexpr int cx = D3Q19::c[I][0], cy = D3Q19::c[I][1], cz = D3Q19::c[I][2];
  T s = T(0);
  bool first = true;
  auto add = [&](auto coef, T v) __attribute__((always_inline)) {
    constexpr int k = decltype(coef)::value;
    if constexpr (k != 0) {
      const T term = k == 1 ? v : k == -1 ? -v : T(k) * v;
      s = first ? term : s + term;
      first = false;
    }
  };
  add(std::integral_constant<int, cx>{}, x);
  add(std::integral_constant<int, cy>{}, y);
  add(std::integral_constant<int, cz>{}, z);
  return s;
}

/// acc += k * v for a compile-time integer k, with no instruction when k = 0.
template <int K, class T>
inline __attribute__((always_inline)) void add_scaled(T& acc, T v) {
  if constexpr (K == 1) {
    acc += v;
  } else if constexpr (K == -1) {
    acc -= v;
  } else if constexpr (K != 0) {
    acc += T(K) * v;
  }
}

}  // namespace lbm
