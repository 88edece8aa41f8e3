/// \brief VTK XML ImageData (.vti) snapshots of cell fields in SI, written with VTK's own writer
/// (binary, zlib-compressed, appended), and the .pvd series that indexes them by physical time.
/// Every file is written to a temporary name and renamed, so a crash leaves the previous one.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace lbm::io {

struct CellArray {
  std::string name;
  int components = 1;         ///< 1 (scalar) or 3 (vector)
  std::vector<float> values;  ///< components * cells, x fastest
};

struct ImageGeometry {
  int nx = 1, ny = 1, nz = 1;
  double spacing = 1.0;                ///< m
  double origin[3] = {0.0, 0.0, 0.0};  ///< m, corner of cell (0, 0, 0)
};

/// Writes `path` (.vti) atomically.
void write_vti(const std::string& path, const ImageGeometry& geometry, const std::vector<CellArray>& arrays);

/// Cells [lo, lo + n) of a box (a rank's block), in the box's cell indices.
struct PieceExtent {
  std::array<int, 3> lo{0, 0, 0}, n{1, 1, 1};
};

/// Writes `path` (.vti) atomically: the piece `piece` of the box `geometry` (its origin and
/// spacing; the piece's extent in the box's point indices), for a .pvti.
void write_vti_piece(const std::string& path, const ImageGeometry& geometry, const PieceExtent& piece,
                     const std::vector<CellArray>& arrays);

/// Writes `path` (.pvti, VTK XML PImageData) atomically: the box `geometry` made of `pieces`
/// (their extents and their files, relative to the .pvti), with the arrays of `arrays` (names and
/// components; the values are in the pieces).
void write_pvti(const std::string& path, const ImageGeometry& geometry,
                const std::vector<std::pair<PieceExtent, std::string>>& pieces, const std::vector<CellArray>& arrays);

/// A wall surface for ParaView: points (m) and quadrilaterals (four point indices each).
struct SurfaceMesh {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 4>> quads;
};

/// Writes `path` (.vtp, VTK XML PolyData) atomically.
void write_vtp(const std::string& path, const SurfaceMesh& mesh);

/// Writes a .pvd collection of (time in s, file relative to the .pvd) atomically.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace lbm::io
