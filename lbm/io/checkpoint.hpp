/// \brief HDF5 checkpoints: named one-dimensional arrays (double, float, uint8) and scalar
/// attributes (numbers and strings) in one file, written to a temporary name and renamed, so a
/// crash leaves the previous checkpoint intact. What goes in is the solver's and the run's
/// business (solver/free_surface_solver.hpp, run/free_surface_run_impl.hpp); this module only stores and checks.
///
/// A checkpoint split over ranks (parallel/checkpoint.hpp) is a manifest and one piece file per
/// rank: each piece holds its rank's block of every per-cell array, and the manifest holds the
/// whole state's values and, for every per-cell array, an HDF5 virtual dataset of the whole box
/// that reads its blocks from the pieces. Any HDF5 reader (read_checkpoint, h5py) sees the
/// manifest as a checkpoint of the whole box; read_checkpoint first checks that every piece is
/// there and belongs to it (HDF5 itself reads a missing piece as zeros, silently). A reader that
/// needs only a box of cells (a rank's block and halo at a restart) reads only those (BoxRead).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace lbm::io {

/// The contents of a checkpoint, held in memory.
struct Checkpoint {
  std::map<std::string, std::vector<double>> f64;
  std::map<std::string, std::vector<float>> f32;
  std::map<std::string, std::vector<std::uint8_t>> u8;
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> strings;
  /// Arrays written straight from the caller's memory (no copy: a run's populations are most of
  /// its memory); stored like the arrays above and read back into them. Exactly one pointer set.
  /// With `run` set, the `n` values are runs of `run` values, one every `stride` values from the
  /// pointer (a rank's owned block of its box: whole x rows of its y range, one run per z).
  struct View {
    std::string name;
    const double* f64 = nullptr;
    const float* f32 = nullptr;
    const std::uint8_t* u8 = nullptr;
    std::size_t n = 0;
    std::size_t run = 0, stride = 0;
  };
  std::vector<View> views;

  /// Throws lbm::Error naming the file and the missing or mismatched entry.
  const std::vector<double>& doubles(const std::string& name) const;
  const std::vector<float>& floats(const std::string& name) const;
  const std::vector<std::uint8_t>& bytes(const std::string& name) const;
  double number(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  std::string source;  ///< the file it was read from (for messages)
};

/// The array `name` of element type V (double, float, or std::uint8_t); throws as the accessors.
template <class V>
const std::vector<V>& array_of(const Checkpoint& c, const std::string& name) {
  if constexpr (std::is_same_v<V, double>)
    return c.doubles(name);
  else if constexpr (std::is_same_v<V, float>)
    return c.floats(name);
  else
    return c.bytes(name);
}

/// Writes `path` atomically (path + ".tmp", then rename); throws lbm::Error naming the file.
void write_checkpoint(const std::string& path, const Checkpoint& c);

/// A box of cells of a grid of `dims` cells (x fastest): first cell `lo`, `n` cells per axis,
/// each axis wrapped periodically (a rank's halo reaches across the box's periodic edges).
struct CellBox {
  std::array<int, 3> lo{}, n{};
};

/// One piece of a checkpoint split over ranks: its file, relative to the manifest's directory,
/// and the block of cells it holds (owned cells, x whole; its arrays in x-fastest order).
struct Piece {
  std::string file;
  CellBox box;
};

/// The directory of the pieces of the manifest `path` (checkpoint/step_N.h5: checkpoint/step_N.ranks).
std::filesystem::path pieces_directory(const std::filesystem::path& manifest);
/// Rank r's piece of the manifest `path`, relative to the manifest's directory
/// (step_N.ranks/rank_000r.h5).
std::string piece_file(const std::filesystem::path& manifest, int r);

/// The type of a per-cell array of a manifest.
enum class ArrayType { kF64, kF32, kU8 };
struct CellArrayName {
  std::string name;
  ArrayType type;
};

/// Writes the manifest `path` atomically: `c` as write_checkpoint writes it (the whole state's
/// values: numbers, strings, arrays that are not per cell), the attribute "pieces" (their files)
/// and, for each of `cell_arrays`, a virtual dataset of the `dims` box made of the `pieces`'
/// datasets of that name. `c.strings` must hold "stamp", which every piece holds too (a piece of
/// another checkpoint is refused at reading). The pieces must tile the box.
void write_manifest(const std::string& path, const Checkpoint& c, std::array<int, 3> dims,
                    const std::vector<Piece>& pieces, const std::vector<CellArrayName>& cell_arrays);

/// What to read of a checkpoint's per-cell arrays: only the cells of `box` of the `dims` grid.
/// An array with dims' product of values is read as the box's cells (x fastest, wrapped), any
/// other array whole. x must be whole (the decomposition never cuts it).
struct BoxRead {
  std::array<int, 3> dims{};
  CellBox box;
};

/// Reads a checkpoint (a single file or a manifest: its pieces are checked first), every array
/// whole or, with `box`, the per-cell arrays' cells of the box; throws lbm::Error for an
/// unreadable or foreign file, or a manifest whose pieces are missing or of another checkpoint.
Checkpoint read_checkpoint(const std::string& path, const BoxRead* box = nullptr);

}  // namespace lbm::io
