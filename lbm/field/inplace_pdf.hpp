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
///
/// Resolving the odd layout takes no division: x + c_i is the cell's index plus the direction's
/// linear offset, corrected where the box wraps periodically by a table indexed by the faces of
/// the box the cell lies on (one byte per cell). A sweep that has a cell's neighbour table already
/// (the wall sweep, the mass exchange, the gas reconstruction) skips even that lookup: sent().
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "lbm/core/aligned_buffer.hpp"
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
  explicit InPlacePdf(const Grid& g) : slots_(g), faces_(std::size_t(g.size()), 0) {
    const index_t plane = index_t(g.nx) * g.ny;
    for (int i = 0; i < Q; ++i) {
      const auto& c = D3Q19::c[i];
      offset_[i] = c[0] + index_t(g.nx) * c[1] + plane * c[2];
      // Face bits: 1, 2 (x = 0, nx - 1), 4, 8 (y), 16, 32 (z); stepping off a face wraps round.
      for (int b = 0; b < 64; ++b) {
        index_t w = 0;
        if (c[0] < 0 && (b & 1)) w += g.nx;
        if (c[0] > 0 && (b & 2)) w -= g.nx;
        if (c[1] < 0 && (b & 4)) w += plane;
        if (c[1] > 0 && (b & 8)) w -= plane;
        if (c[2] < 0 && (b & 16)) w += g.size();
        if (c[2] > 0 && (b & 32)) w -= g.size();
        wrap_[b][i] = w;
      }
    }
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y)
        for (int x = 0; x < g.nx; ++x)
          faces_[std::size_t(g.index(x, y, z))] =
              std::uint8_t((x == 0) | (x == g.nx - 1) << 1 | (y == 0) << 2 | (y == g.ny - 1) << 3 | (z == 0) << 4 |
                           (z == g.nz - 1) << 5);
  }

  const Grid& grid() const { return slots_.grid(); }
  std::size_t bytes() const { return slots_.bytes() + faces_.bytes(); }
  /// True after an even step: every cell's post-collision populations are in its own slots.
  bool after_even() const { return after_even_; }
  /// The step that comes next reads the layout left by the last one.
  void stepped() { after_even_ = !after_even_; }
  void set_after_even(bool v) { after_even_ = v; }

  /// True while the slots are in the two-lattice order: slot (n, i) holds population i of cell n
  /// (a checkpoint's arrays; operator() reads it too, a kernel must not run on it).
  bool cellwise() const { return cellwise_; }
  /// Rearranges the slots into the two-lattice order, in place (one direction's array of scratch):
  /// after an even step the arrays i and opposite(i) swap; after an odd step each array i shifts
  /// by -c_i.
  void to_cellwise() {
    if (cellwise_) return;
    reorder(true);
    cellwise_ = true;
  }
  /// Back from the two-lattice order into the layout after an even (or an odd) step.
  void from_cellwise(bool after_even) {
    after_even_ = after_even;
    if (!cellwise_) return;
    cellwise_ = false;
    reorder(false);
  }

  PdfField<T>& slots() { return slots_; }
  const PdfField<T>& slots() const { return slots_; }

  /// The post-collision population i of cell n, where nb is n + c_i wrapped (the caller's
  /// neighbour table, field/cell_loops.hpp neighbour_indices): no lookup of the box faces.
  T& sent(index_t n, int i, index_t nb) { return slots_(after_even_ || cellwise_ ? n : nb, slot_dir(i)); }
  T sent(index_t n, int i, index_t nb) const { return slots_(after_even_ || cellwise_ ? n : nb, slot_dir(i)); }

  /// The post-collision population i of cell n.
  T& operator()(index_t n, int i) { return slots_(slot_cell(n, i), slot_dir(i)); }
  T operator()(index_t n, int i) const { return slots_(slot_cell(n, i), slot_dir(i)); }

 private:
  int slot_dir(int i) const { return after_even_ && !cellwise_ ? D3Q19::opposite(i) : i; }
  /// Between the AA layout of after_even_ and the two-lattice order (`to`: into the latter).
  void reorder(bool to) {
    const index_t cells = slots_.grid().size();
    if (after_even_) {
      for (int i = 1; i < Q; i += 2) std::swap_ranges(slots_.dir(i), slots_.dir(i) + cells, slots_.dir(i + 1));
      return;
    }
    AlignedBuffer<T> scratch(std::size_t(cells), T(0));
    for (int i = 1; i < Q; ++i) {
      T* d = slots_.dir(i);
      std::copy(d, d + cells, scratch.data());
      // Population i of cell n is in slot i of n + c_i.
#pragma omp parallel for schedule(static) if (cells > 4096)
      for (index_t n = 0; n < cells; ++n) {
        const index_t m = n + offset_[i] + wrap_[faces_[std::size_t(n)]][i];
        if (to)
          d[n] = scratch[std::size_t(m)];
        else
          d[m] = scratch[std::size_t(n)];
      }
    }
  }
  /// The cell whose slot i holds population i of cell n: n itself after an even step (or in the
  /// two-lattice order), else n + c_i.
  index_t slot_cell(index_t n, int i) const {
    if (after_even_ || cellwise_) return n;
    return n + offset_[i] + wrap_[faces_[std::size_t(n)]][i];
  }

  PdfField<T> slots_;
  AlignedBuffer<std::uint8_t> faces_;  ///< the box faces each cell lies on (bits as in the constructor)
  index_t offset_[Q] = {};             ///< linear index offset of c_i
  index_t wrap_[64][Q] = {};           ///< the periodic correction of that offset, by face bits
  bool after_even_ = false;
  bool cellwise_ = false;
};

}  // namespace lbm
