/// \brief One population set streamed in place by the AA pattern (Bailey et al., ICPP 2009), seen
/// by every other module as the post-collision state of each cell, as a two-lattice field is.
///
/// The storage alternates between two layouts (S = the SoA slots, c_i the lattice velocities):
///  - after an even step the post-collision population i of cell x is in S(x, opposite(i));
///  - after an odd step (and at the start) it is in S(x + c_i, i), where x + c_i pulls it.
/// operator()(x, i) resolves either layout, so the wall sweep, the moments, the momentum exchange
/// and the diagnostics read and write "population i that cell x sent" without knowing the layout.
/// In both layouts the slot that cell x pulls its population i from in the next step is the one
/// holding the post-collision population i of x - c_i, as in the two-lattice scheme: writing the
/// wall's (or the gas's) post-collision population is what fills a boundary link.
/// The kernels (collision/stream_collide_fast.hpp) address the slots directly.
#pragma once

#include <cstddef>

#include "lbm/core/types.hpp"
#include "lbm/field/grid.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

template <Real T>
class InPlacePdf {
 public:
  using value_type = T;
  static constexpr int Q = D3Q19::Q;

  InPlacePdf() = default;
  explicit InPlacePdf(const Grid& g) : slots_(g) {}

  const Grid& grid() const { return slots_.grid(); }
  std::size_t bytes() const { return slots_.bytes(); }
  /// True after an even step: every cell's post-collision populations are in its own slots.
  bool after_even() const { return after_even_; }
  /// The step that comes next reads the layout left by the last one.
  void stepped() { after_even_ = !after_even_; }
  void set_after_even(bool v) { after_even_ = v; }

  PdfField<T>& slots() { return slots_; }
  const PdfField<T>& slots() const { return slots_; }

  /// The post-collision population i of cell n.
  T& operator()(index_t n, int i) { return slots_(slot_cell(n, i), slot_dir(i)); }
  T operator()(index_t n, int i) const { return slots_(slot_cell(n, i), slot_dir(i)); }

 private:
  int slot_dir(int i) const { return after_even_ ? D3Q19::opposite(i) : i; }
  index_t slot_cell(index_t n, int i) const {
    if (after_even_ || i == 0) return n;
    const Grid& g = slots_.grid();
    const auto [x, y, z] = g.coords(n);
    const auto& c = D3Q19::c[i];
    return g.neighbour(x, y, z, c[0], c[1], c[2]);
  }

  PdfField<T> slots_;
  bool after_even_ = false;
};

}  // namespace lbm
