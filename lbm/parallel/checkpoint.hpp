/// \brief Checkpoints of a run on ranks, readable on any number of ranks.
///
/// The owned blocks of every state array are gathered on the root into the global arrays, in the
/// layout a serial run writes (io/checkpoint.hpp, the same names), so one file serves a restart
/// on 1, 2 or 4 ranks or any other split: every rank reads the file and takes its box (owned
/// cells and halo) out of each array. The root holds one global array at a time besides the
/// file's contents; at the sizes of docs/scaling.md's model (30 million cells) that is 0.24 GB
/// an array, 4.6 GB the file's populations, on one node: past that, per-rank files or parallel
/// HDF5 would be needed (not built).
#pragma once

#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "lbm/io/checkpoint.hpp"
#include "lbm/parallel/distributed.hpp"

namespace lbm::parallel {

/// The global array of one state array of `d`: the owned blocks gathered on the root (empty
/// elsewhere), or, for a value of the whole state (not one per cell: the colour model's liquid
/// level, the same on every rank), the rank's own values.
template <class Solver, class E>
std::vector<std::remove_cv_t<E>> gather_array(Distributed<Solver>& d, E* p, std::size_t n) {
  if (n != std::size_t(d.block().local().size())) return std::vector<std::remove_cv_t<E>>(p, p + n);
  return gather_owned(d.block(), d.comm(), p);
}

/// Writes the distributed state (and `numbers`) to `path` from the root; collective.
template <class Solver>
void write_checkpoint(const std::string& path, Distributed<Solver>& d, const std::map<std::string, double>& numbers) {
  io::Checkpoint c;
  c.numbers = numbers;
  d.solver().clear_scratch();
  d.solver().visit_state([&](const char* name, auto* p, std::size_t n) {
    using V = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
    auto global = gather_array(d, p, n);
    if (!d.comm().root()) return;
    if constexpr (std::is_same_v<V, double>)
      c.f64[name] = std::move(global);
    else if constexpr (std::is_same_v<V, float>)
      c.f32[name] = std::move(global);
    else
      c.u8[name] = std::vector<std::uint8_t>(global.begin(), global.end());
  });
  // An error on the root (a full disk) must reach every rank, or they would wait for ever.
  std::string error;
  if (d.comm().root()) try {
      io::write_checkpoint(path, c);
    } catch (const std::exception& e) {
      error = e.what();
    }
  std::int64_t n = std::int64_t(error.size());
  d.comm().broadcast(&n, sizeof n);
  error.resize(std::size_t(n));
  d.comm().broadcast(error.data(), error.size());
  if (!error.empty()) throw Error(error);
}

/// The whole box's state assembled on the root: every state array of `whole` (a solver of the
/// global box, on the root only; null elsewhere) set from the ranks' owned blocks, so the serial
/// code (figures, snapshots, checkpoints) reads it as if it had run the steps itself; collective.
template <class Solver>
void gather_state(Distributed<Solver>& d, Solver* whole) {
  std::vector<std::vector<char>> arrays;
  d.solver().visit_state([&](const char*, auto* p, std::size_t n) {
    const auto global = gather_array(d, p, n);
    const auto* b = reinterpret_cast<const char*>(global.data());
    arrays.emplace_back(b, b + global.size() * sizeof(global[0]));
  });
  if (!whole) return;
  std::size_t k = 0;
  whole->visit_state([&](const char* name, auto* p, std::size_t n) {
    if (k >= arrays.size() || arrays[k].size() != n * sizeof(*p))
      throw Error(std::string("gather_state: array ") + name + " does not match the whole box");
    std::memcpy(p, arrays[k].data(), arrays[k].size());
    ++k;
  });
}

/// Loads this rank's box of every state array from a checkpoint of the whole box (written on any
/// number of ranks, or by a serial run) and its step counter ("step"); returns the file's
/// contents (its numbers). The solver must have been initialised from the same case first (the
/// walls' reference densities come from the initial state, as in the serial restart).
template <class Solver>
io::Checkpoint read_checkpoint(const std::string& path, Distributed<Solver>& d) {
  io::Checkpoint c = io::read_checkpoint(path);
  const Block& b = d.block();
  d.solver().visit_state([&](const char* name, auto* p, std::size_t n) {
    using V = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
    auto take = [&](const auto& global) {
      if (n != std::size_t(b.local().size())) {  // a value of the whole state
        if (global.size() != n)
          throw Error(path + ": array " + name + " has " + std::to_string(global.size()) + " values, not " +
                      std::to_string(n));
        std::copy(global.begin(), global.end(), p);
        return;
      }
      if (global.size() != std::size_t(b.global.size()))
        throw Error(path + ": array " + name + " has " + std::to_string(global.size()) + " values, the case's box " +
                    std::to_string(b.global.size()));
      copy_box(b, global.data(), p);
    };
    take(io::array_of<V>(c, name));
  });
  d.solver().state_loaded(long(c.number("step")));
  return c;
}

}  // namespace lbm::parallel
