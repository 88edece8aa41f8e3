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

}  // namespace lbm
