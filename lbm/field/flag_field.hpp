/// \brief Cell types as one byte per cell.
#pragma once

#include <cstdint>

#include "lbm/core/aligned_buffer.hpp"
#include "lbm/field/grid.hpp"

namespace lbm {

enum CellFlag : std::uint8_t {
  kFluid = 1u << 0,               ///< collided and streamed; its mass is its density
  kWall = 1u << 1,                ///< solid: never collided; its slots carry the wall's reflected populations
  kInterface = 1u << 2,           ///< free surface: collided, with a tracked mass m and fill m / rho
  kGas = 1u << 3,                 ///< void: never updated; its slots carry the reconstructed populations
  kLiquid = kFluid | kInterface,  ///< the cells that are collided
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
  bool is_liquid(index_t n) const { return data_[std::size_t(n)] & kLiquid; }
  bool is_interface(index_t n) const { return data_[std::size_t(n)] & kInterface; }
  std::size_t bytes() const { return data_.bytes(); }
  std::uint8_t* data() { return data_.data(); }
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
