/// \brief Checkpoints of a run on ranks: a piece file per rank and a manifest, readable on any
/// number of ranks.
///
/// Each rank writes its owned block of every per-cell state array to its own piece,
/// `step_N.ranks/rank_K.h5` beside the manifest `step_N.h5`; nothing is gathered. The root then
/// writes the manifest: the run's and the whole state's values (numbers, strings, arrays that
/// are not per cell) and, for each per-cell array, a virtual dataset of the whole box made of the
/// pieces (io/checkpoint.hpp). The manifest reads as the serial checkpoint of the same state
/// (the same names and global arrays: a serial restart reads it, and so does h5py). At a restart
/// on any number of ranks each rank reads only its box (owned cells and halo) of each array, of a
/// manifest or of a serial file alike. (gather_state is the gather of outputs, not of
/// checkpoints: the root's whole-box copy that the serial code measures, run/ranks.hpp.)
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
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

/// Writes the checkpoint `path` of the distributed state: the pieces, then, once every piece is
/// written, the manifest with `meta` (the run's numbers, strings and arrays; "step" is copied
/// into the pieces); collective. Returns the first rank's error on every rank (empty: written).
/// The root first empties the pieces' directory of an earlier checkpoint of the same name.
template <class Solver>
std::string write_checkpoint(const std::string& path, Distributed<Solver>& d, const io::Checkpoint& meta) {
  namespace fs = std::filesystem;
  const Communicator& comm = d.comm();
  const Block& b = d.block();
  // The stamp ties the pieces to this manifest (a piece left from another checkpoint of the same
  // name is refused at reading); the root's clock, sent to every rank with the go-ahead.
  char stamp[64] = {};
  std::string error;
  if (comm.root()) {
    const auto it = meta.numbers.find("step");
    std::snprintf(stamp, sizeof stamp, "step %.0f, %lld", it == meta.numbers.end() ? -1.0 : it->second,
                  static_cast<long long>(std::chrono::system_clock::now().time_since_epoch().count()));
    std::error_code ec;
    fs::remove_all(io::pieces_directory(path), ec);
    fs::create_directories(io::pieces_directory(path), ec);
    if (ec) error = "cannot create " + io::pieces_directory(path).string() + ": " + ec.message();
  }
  std::int64_t failed = !error.empty();
  comm.broadcast(&failed, sizeof failed);
  comm.broadcast(stamp, sizeof stamp);
  std::vector<io::CellArrayName> cells;
  io::Checkpoint piece, whole = meta;
  if (!failed) {
    piece.strings["stamp"] = stamp;
    if (meta.numbers.count("step")) piece.numbers["step"] = meta.numbers.at("step");
    d.solver().clear_scratch();
    // A per-cell array is written from the solver's memory (no copy): the owned block is whole x
    // rows of the owned y range, one run per owned z layer, a layer of the box apart.
    const Grid local = b.local();
    const std::size_t first = std::size_t(local.index(0, b.halo[1], b.halo[2]));
    const std::size_t run = std::size_t(local.nx) * std::size_t(b.owned_n[1]);
    const std::size_t stride = std::size_t(local.nx) * std::size_t(local.ny);
    const std::size_t owned = run * std::size_t(b.owned_n[2]);
    d.solver().visit_state([&](const char* name, auto* p, std::size_t n) {
      using V = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
      constexpr io::ArrayType type = std::is_same_v<V, double>  ? io::ArrayType::kF64
                                     : std::is_same_v<V, float> ? io::ArrayType::kF32
                                                                : io::ArrayType::kU8;
      if (n != std::size_t(local.size())) {  // a value of the whole state: in the manifest
        if constexpr (std::is_same_v<V, double>)
          whole.f64[name].assign(p, p + n);
        else if constexpr (std::is_same_v<V, float>)
          whole.f32[name].assign(p, p + n);
        else
          whole.u8[name].assign(p, p + n);
        return;
      }
      cells.push_back({name, type});
      io::Checkpoint::View v{name};
      v.n = owned, v.run = run, v.stride = stride;
      if constexpr (std::is_same_v<V, double>)
        v.f64 = p + first;
      else if constexpr (std::is_same_v<V, float>)
        v.f32 = p + first;
      else {
        static_assert(sizeof(V) == 1, "a state array is double, float or one byte a cell");
        v.u8 = reinterpret_cast<const std::uint8_t*>(p + first);
      }
      piece.views.push_back(v);
    });
    try {
      io::write_checkpoint((fs::path(path).parent_path() / io::piece_file(path, comm.rank())).string(), piece);
    } catch (const std::exception& e) {
      error = e.what();
      if (error.empty()) error = "rank " + std::to_string(comm.rank()) + " could not write its checkpoint piece";
    }
  }
  // The first rank's error, else the manifest's.
  error = first_error(comm, error);
  if (error.empty() && comm.root()) try {
      whole.strings["stamp"] = stamp;
      std::vector<io::Piece> pieces;
      for (int r = 0; r < comm.size(); ++r) {
        const Block rb = make_block(b.global, b.dims, r, b.width, b.cuts);
        pieces.push_back({io::piece_file(path, r), {rb.owned_lo, rb.owned_n}});
      }
      io::write_manifest(path, whole, {b.global.nx, b.global.ny, b.global.nz}, pieces, cells);
    } catch (const std::exception& e) {
      error = e.what();
    }
  return first_error(comm, comm.root() ? error : std::string());
}

/// The whole box's state assembled on the root: every state array of `whole` (a solver of the
/// global box, on the root only; null elsewhere) set from the ranks' owned blocks, so the serial
/// code (figures, snapshots, checkpoints) reads it as if it had run the steps itself; collective.
template <class Solver, class Whole>
void gather_state(Distributed<Solver>& d, Whole* whole) {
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

/// Loads this rank's box of every state array from a checkpoint of the whole box (a manifest
/// written on any number of ranks, or a serial run's file), reading only the box's cells, and its
/// step counter ("step"); returns the file's contents (its numbers; its per-cell arrays are the
/// box's). The solver must have been initialised from the same case first (the walls'
/// reference densities come from the initial state, as in the serial restart).
template <class Solver>
io::Checkpoint read_checkpoint(const std::string& path, Distributed<Solver>& d) {
  const Block& b = d.block();
  const Grid local = b.local();
  const io::BoxRead box{{b.global.nx, b.global.ny, b.global.nz}, {b.origin(), {local.nx, local.ny, local.nz}}};
  io::Checkpoint c = io::read_checkpoint(path, &box);
  d.solver().visit_state([&](const char* name, auto* p, std::size_t n) {
    using V = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
    const auto& values = io::array_of<V>(c, name);
    if (values.size() != n) {
      const bool per_cell = n == std::size_t(local.size());
      throw Error(
          path + ": array " + name + " has " + std::to_string(values.size()) + " values, not " +
          (per_cell ? "one per cell of the case's box, " + std::to_string(b.global.size()) : std::to_string(n)));
    }
    std::copy(values.begin(), values.end(), p);
  });
  d.solver().state_loaded(long(c.number("step")));
  return c;
}

}  // namespace lbm::parallel
