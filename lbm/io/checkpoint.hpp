/// \brief HDF5 checkpoints: named one-dimensional arrays (double, float, uint8) and scalar
/// attributes (numbers and strings) in one file, written to a temporary name and renamed, so a
/// crash leaves the previous checkpoint intact. What goes in is the solver's and the run's
/// business (solver/free_surface_solver.hpp, run/runner.cpp); this module only stores and checks.
#pragma once

#include <cstddef>
#include <cstdint>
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
  struct View {
    std::string name;
    const double* f64 = nullptr;
    const float* f32 = nullptr;
    const std::uint8_t* u8 = nullptr;
    std::size_t n = 0;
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

/// Reads a checkpoint; throws lbm::Error for an unreadable or foreign file.
Checkpoint read_checkpoint(const std::string& path);

}  // namespace lbm::io
