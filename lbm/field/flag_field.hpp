/// \brief Cell types as one byte per cell.
#pragma once

#include <cstdint>

#include "lbm/core/aligned_buffer.hpp"
#include "lbm/field/grid.hpp"

namespace lbm {

enum CellFlag : std::uint8_t {
  kFluid = 1u << 0,  ///< collided and streamed
  kWall = 1u << 1,   ///< solid: never collided; its slots carry the wall's reflected populations
};

class FlagField {
 public:
  FlagField() = default;
  explicit FlagField(const Grid& g, std::uint8_t value = kFluid) : grid_(g), data_(g.size(), value) {}
  const Grid& grid() const { return grid_; }
  std::uint8_t& operator[](index_t n) { return data_[std::size_t(n)]; }
  std::uint8_t operator[](index_t n) const { return data_[std::size_t(n)]; }
  bool is_fluid(index_t n) const { return data_[std::size_t(n)] & kFluid; }
  bool is_wall(index_t n) const { return data_[std::size_t(n)] & kWall; }
  const std::uint8_t* data() const { return data_.data(); }
  index_t count(std::uint8_t flag) const {
    index_t c = 0;
    for (index_t n = 0; n < grid_.size(); ++n) c += (data_[std::size_t(n)] & flag) ? 1 : 0;
    return c;
  }

 private:
  Grid grid_{};
  AlignedBuffer<std::uint8_t> data_;
};

}  // namespace lbm
