/// \brief Structure-of-arrays population field, stored shifted by the weights (f_i - w_i rho_0).
///
/// One contiguous allocation holds the 19 arrays; each array is padded so that the pitch is not a
/// multiple of 4 KiB (19 arrays at such a pitch fall into the same cache sets and cost 3x here).
/// The populations are stored as g_i = f_i - w_i rho_0 with rho_0 = 1 ("DDF shifting", Lehmann
/// et al., PRE 106, 015308, 2022), so float storage keeps the small non-equilibrium stresses of a
/// quasi-static bed. Every formula in collision/ and boundary/ is written for g directly: the
/// shift cancels in the collision and in any interpolation whose coefficients sum to one.
#pragma once

#include <cstddef>

#include "lbm/core/aligned_buffer.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/grid.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

template <Real T>
class PdfField {
 public:
  using value_type = T;
  static constexpr int Q = D3Q19::Q;

  PdfField() = default;
  explicit PdfField(const Grid& g) : grid_(g), pitch_(padded_pitch(g.size())), data_(Q * pitch_, T(0)) {}

  static std::size_t padded_pitch(index_t n) {
    constexpr std::size_t line = 64 / sizeof(T);
    std::size_t p = ((std::size_t(n) + line - 1) / line) * line;
    if ((p * sizeof(T)) % 4096 == 0 || (p * sizeof(T)) % 4096 > 4096 - 192) p += 192 / sizeof(T);
    return p;
  }

  const Grid& grid() const { return grid_; }
  std::size_t pitch() const { return pitch_; }
  std::size_t bytes() const { return data_.bytes(); }

  T* dir(int i) { return data_.data() + std::size_t(i) * pitch_; }
  const T* dir(int i) const { return data_.data() + std::size_t(i) * pitch_; }
  T& operator()(index_t n, int i) { return data_[std::size_t(i) * pitch_ + std::size_t(n)]; }
  T operator()(index_t n, int i) const { return data_[std::size_t(i) * pitch_ + std::size_t(n)]; }

  /// Population i of cell n, where nb is n + c_i: the in-place layout's fast access
  /// (field/inplace_pdf.hpp), which the sweeps that know a cell's neighbours use; here nb is unused.
  T& sent(index_t n, int i, index_t) { return (*this)(n, i); }
  T sent(index_t n, int i, index_t) const { return (*this)(n, i); }

  void swap(PdfField& other) noexcept {
    std::swap(grid_, other.grid_);
    std::swap(pitch_, other.pitch_);
    data_.swap(other.data_);
  }

 private:
  Grid grid_{};
  std::size_t pitch_ = 0;
  AlignedBuffer<T> data_;
};

}  // namespace lbm
