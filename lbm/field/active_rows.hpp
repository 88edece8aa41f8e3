/// \brief The cells a free-surface step must visit: per x-row (y, z) of the box, the range of x
/// that covers every liquid cell of the row and of its eight neighbouring rows, widened by one
/// cell. Every cell that can change in a step (a liquid cell, or a gas cell that a filling
/// neighbour turns into interface) lies inside; gas far from the liquid is never visited, so the
/// work of a step follows the liquid, not the box.
///
/// After the conversions of a step the new liquid lies inside the old ranges, so update() scans
/// only the old ranges (a cost of the order of the liquid cells), then widens again.
#pragma once

#include <algorithm>
#include <vector>

#include "lbm/field/flag_field.hpp"
#include "lbm/field/grid.hpp"

namespace lbm {

class ActiveRows {
 public:
  /// Full scan of the box (at set-up).
  void rebuild(const FlagField& flags) {
    const Grid& g = flags.grid();
    grid_ = g;
    rows_ = g.ny * g.nz;
    lo_.assign(std::size_t(rows_), 0), hi_.assign(std::size_t(rows_), g.nx - 1);
    scan(flags);
  }

  /// Liquid extents from a scan of the current ranges, then widened.
  void update(const FlagField& flags) { scan(flags); }

  int rows() const { return rows_; }
  int lo(int row) const { return lo_[std::size_t(row)]; }
  int hi(int row) const { return hi_[std::size_t(row)]; }
  /// Cells inside the ranges (the work of a sweep).
  index_t cells() const {
    index_t n = 0;
    for (int r = 0; r < rows_; ++r) n += std::max(0, hi_[std::size_t(r)] - lo_[std::size_t(r)] + 1);
    return n;
  }
  /// fn(n) for every cell index inside the ranges, serially in a fixed order (for sums that must
  /// not depend on the number of threads).
  template <class Fn>
  void for_each_serial(Fn&& fn) const {
    for (int r = 0; r < rows_; ++r)
      for (int x = lo_[std::size_t(r)]; x <= hi_[std::size_t(r)]; ++x) fn(index_t(r) * grid_.nx + x);
  }

 private:
  void scan(const FlagField& flags) {
    const Grid& g = grid_;
    std::vector<int> llo(static_cast<std::size_t>(rows_)), lhi(static_cast<std::size_t>(rows_));
#pragma omp parallel for schedule(static) if (rows_ > 256)
    for (int r = 0; r < rows_; ++r) {
      int a = g.nx, b = -1;
      const index_t base = index_t(r) * g.nx;
      for (int x = lo_[std::size_t(r)]; x <= hi_[std::size_t(r)]; ++x)
        if (flags[base + x] & kLiquid) {
          a = x;
          break;
        }
      for (int x = hi_[std::size_t(r)]; x >= a; --x)
        if (flags[base + x] & kLiquid) {
          b = x;
          break;
        }
      llo[std::size_t(r)] = a, lhi[std::size_t(r)] = b;
    }
#pragma omp parallel for schedule(static) if (rows_ > 256)
    for (int r = 0; r < rows_; ++r) {
      const int y = r % g.ny, z = r / g.ny;
      int a = g.nx, b = -1;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          const int rr = Grid::wrap_near(y + dy, g.ny) + g.ny * Grid::wrap_near(z + dz, g.nz);
          a = std::min(a, llo[std::size_t(rr)]), b = std::max(b, lhi[std::size_t(rr)]);
        }
      if (b < a) {  // no liquid near this row
        lo_[std::size_t(r)] = 0, hi_[std::size_t(r)] = -1;
        continue;
      }
      // One cell of margin; a range that reaches an end of the row takes the whole row, so the
      // periodic wrap along x is always covered.
      a -= 1, b += 1;
      if (a < 0 || b > g.nx - 1) a = 0, b = g.nx - 1;
      lo_[std::size_t(r)] = a, hi_[std::size_t(r)] = b;
    }
  }

  Grid grid_;
  int rows_ = 0;
  std::vector<int> lo_, hi_;
};

}  // namespace lbm
