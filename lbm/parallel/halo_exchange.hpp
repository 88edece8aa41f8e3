/// \brief Moving cells between ranks: the halo exchange of every array of a solver's state, and
/// the gather of the owned blocks to the root as global arrays.
///
/// What is exchanged is exactly what a checkpoint holds (the solver's visit_state(): populations,
/// flags, masses, fills, tau, source memory): the state every later step depends on, the
/// populations of liquid (free surface) or fluid (colour gradient) cells only (the rest are
/// scratch or never written). The halo of a rank's box is therefore, after an exchange, the
/// serial run's state of those cells. Axes are exchanged one after the other (z, then y over the
/// z halo too), so the edges and corners of the halo come from the diagonal neighbours without
/// messages of their own.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "lbm/core/error.hpp"
#include "lbm/field/flag_field.hpp"
#include "lbm/field/grid.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/parallel/decomposition.hpp"

namespace lbm::parallel {

/// fn(first cell, cells) for each contiguous run of the cells of `g` whose coordinate along
/// `axis` (1: y, 2: z) lies in [lo, lo + n).
template <class Fn>
void for_each_layer_run(const Grid& g, int axis, int lo, int n, Fn&& fn) {
  if (axis == 2) {
    fn(g.index(0, 0, lo), index_t(g.nx) * g.ny * n);
    return;
  }
  for (int z = 0; z < g.nz; ++z) fn(g.index(0, lo, z), index_t(g.nx) * n);
}

/// fn(local first cell, global first cell, cells) for each contiguous run of the owned cells.
template <class Fn>
void for_each_owned_run(const Block& b, Fn&& fn) {
  const Grid local = b.local();
  for (int z = 0; z < b.owned_n[2]; ++z)
    fn(local.index(0, b.halo[1], b.halo[2] + z), b.global.index(0, b.owned_lo[1], b.owned_lo[2] + z),
       index_t(b.global.nx) * b.owned_n[1]);
}

class HaloExchange {
 public:
  HaloExchange(const Block& b, const Communicator& comm) : block_(b), comm_(comm) {}

  /// Overwrites the halo of every state array of `solver` with the neighbours' owned cells. The
  /// arrays the solver calls sparse (`halo_sparse(name)`: the populations) go only for the cells
  /// of `halo_cell(c)`: the free surface's liquid cells (a gas or wall cell's populations are
  /// scratch, rewritten before they are read: FreeSurfaceSolver::clear_scratch; leaving them out
  /// halves the traffic of a third-full drum), the colour gradient's fluid cells (a wall cell's
  /// populations are never written). The other arrays go whole, first, so the receiver knows
  /// from the flags just received which cells' values follow (the colour gradient's walls do not
  /// move: its flags are the same on both sides without being sent). Only arrays of one value per
  /// cell are exchanged: a value of the whole state (the colour model's liquid level) is computed
  /// from global sums, the same on every rank.
  template <class Solver>
  void exchange(Solver& solver) {
    const Grid g = block_.local();
    const std::size_t cells = std::size_t(g.size());
    auto sparse = [&](const char* name) { return solver.halo_sparse(name); };
    for (int axis : {2, 1}) {
      if (!block_.cut(axis)) continue;
      const int h = block_.halo[std::size_t(axis)], n = block_.owned_n[std::size_t(axis)];
      // Side -1: my first owned layers go down, into the lower neighbour's upper halo, while
      // my upper halo comes from the upper neighbour's first owned layers; side +1 the mirror.
      for (int side : {-1, +1}) {
        const int send_lo = side < 0 ? h : n;  // owned layers next to that side
        const int recv_lo = side < 0 ? h + n : 0;
        // The cells of the layers sent that the sparse arrays go for, in order (halo_cell).
        sparse_cells_.clear();
        for_each_layer_run(g, axis, send_lo, h, [&](index_t first, index_t cells) {
          for (index_t c = first; c < first + cells; ++c)
            if (solver.halo_cell(c)) sparse_cells_.push_back(c);
        });
        // The message's size, laid out as it is packed below (the other arrays, then the
        // populations, each from an 8-byte boundary).
        std::size_t bytes = 0;
        for (int pass = 0; pass < 2; ++pass)
          solver.visit_state([&](const char* name, auto* p, std::size_t count) {
            if (count != cells || sparse(name) != (pass == 1)) return;
            const std::size_t e = sizeof(*p);
            bytes = pad(bytes) + (pass == 1 ? sparse_cells_.size() * e : layer_cells(g, axis, h) * e);
          });
        if (send_.size() < bytes) send_.resize(bytes);
        std::size_t at = 0;
        for (int pass = 0; pass < 2; ++pass)
          solver.visit_state([&](const char* name, auto* p, std::size_t count) {
            if (count != cells || sparse(name) != (pass == 1)) return;
            using E = std::remove_pointer_t<decltype(p)>;
            at = pad(at);
            if (pass == 0) {
              for_each_layer_run(g, axis, send_lo, h, [&](index_t first, index_t cells) {
                std::memcpy(send_.data() + at, p + first, std::size_t(cells) * sizeof(E));
                at += std::size_t(cells) * sizeof(E);
              });
              return;
            }
            E* out = reinterpret_cast<E*>(send_.data() + at);  // the buffer is aligned for any E
            for (std::size_t k = 0; k < sparse_cells_.size(); ++k) out[k] = p[sparse_cells_[k]];
            at += sparse_cells_.size() * sizeof(E);
          });
        const int to = block_.neighbour(axis, side), from = block_.neighbour(axis, -side);
        const int tag = 10 + axis * 4 + (side > 0) * 2;
        if (at != bytes) throw Error("halo exchange: the packed message does not have the size it was given");
        std::uint64_t send_bytes = at, recv_bytes = 0;
        const auto t0 = std::chrono::steady_clock::now();
        comm_.sendrecv(&send_bytes, sizeof send_bytes, to, &recv_bytes, sizeof recv_bytes, from, tag);
        if (recv_.size() < recv_bytes) recv_.resize(recv_bytes);
        comm_.sendrecv(send_.data(), at, to, recv_.data(), recv_bytes, from, tag + 1);
        transfer_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::size_t from_at = 0;
        for (int pass = 0; pass < 2; ++pass) {
          if (pass == 1) {  // the receiver's cells of the sparse arrays, from the flags just received
            sparse_cells_.clear();
            for_each_layer_run(g, axis, recv_lo, h, [&](index_t first, index_t cells) {
              for (index_t c = first; c < first + cells; ++c)
                if (solver.halo_cell(c)) sparse_cells_.push_back(c);
            });
          }
          solver.visit_state([&](const char* name, auto* p, std::size_t count) {
            if (count != cells || sparse(name) != (pass == 1)) return;
            using E = std::remove_pointer_t<decltype(p)>;
            from_at = pad(from_at);
            const std::size_t need = (pass == 0 ? layer_cells(g, axis, h) : sparse_cells_.size()) * sizeof(E);
            if (from_at + need > recv_bytes)
              throw Error("halo exchange: a neighbour's message is shorter than its halo");
            if (pass == 0) {
              for_each_layer_run(g, axis, recv_lo, h, [&](index_t first, index_t cells) {
                std::memcpy(p + first, recv_.data() + from_at, std::size_t(cells) * sizeof(E));
                from_at += std::size_t(cells) * sizeof(E);
              });
              return;
            }
            const E* in = reinterpret_cast<const E*>(recv_.data() + from_at);
            for (std::size_t k = 0; k < sparse_cells_.size(); ++k) p[sparse_cells_[k]] = in[k];
            from_at += need;
          });
        }
        if (from_at != recv_bytes) throw Error("halo exchange: a neighbour's message is longer than its halo");
        bytes_ += at;
      }
    }
    ++exchanges_;
  }

  /// Bytes this rank sent per exchange (the halo traffic of one step).
  double bytes_per_exchange() const { return exchanges_ ? double(bytes_) / double(exchanges_) : 0.0; }
  /// Wall-clock seconds in the messages themselves (MPI_Sendrecv: the transfer and the wait for
  /// the neighbour to reach it); the rest of an exchange is packing and unpacking. Only the
  /// messages could overlap interior work (docs/scaling.md).
  double transfer_seconds() const { return transfer_s_; }

 private:
  Block block_;
  const Communicator& comm_;
  static std::size_t layer_cells(const Grid& g, int axis, int h) {
    return std::size_t(g.nx) * std::size_t(h) * std::size_t(axis == 2 ? g.ny : g.nz);
  }
  /// Every array starts on an 8-byte boundary of the message, so that it is read and written
  /// through its own type (the buffers come from operator new: aligned for any of them).
  static std::size_t pad(std::size_t at) { return (at + 7) & ~std::size_t(7); }
  std::vector<char> send_, recv_;
  std::vector<index_t> sparse_cells_;
  std::size_t bytes_ = 0;
  long exchanges_ = 0;
  double transfer_s_ = 0;
};

/// This rank's owned block of a local array, x fastest (its part of a gather).
template <class E>
std::vector<std::remove_cv_t<E>> owned_values(const Block& b, const E* local) {
  std::vector<std::remove_cv_t<E>> mine;
  mine.reserve(std::size_t(b.owned_n[0]) * std::size_t(b.owned_n[1]) * std::size_t(b.owned_n[2]));
  for_each_owned_run(
      b, [&](index_t first, index_t, index_t cells) { mine.insert(mine.end(), local + first, local + first + cells); });
  return mine;
}

/// The owned cells of one state array of every rank, assembled on the root as the global array
/// (returned there; empty elsewhere). `local` is this rank's array over its box.
template <class E>
std::vector<E> gather_owned(const Block& b, const Communicator& comm, const E* local) {
  const std::vector<E> mine = owned_values(b, local);
  const std::vector<char> all = comm.gather(mine.data(), mine.size() * sizeof(E));
  std::vector<E> global;
  if (!comm.root()) return global;
  global.resize(std::size_t(b.global.size()));
  std::size_t at = 0;
  for (int r = 0; r < comm.size(); ++r) {
    const Block rb = make_block(b.global, b.dims, r, b.width, b.cuts);
    for_each_owned_run(rb, [&](index_t, index_t gfirst, index_t cells) {
      std::memcpy(global.data() + gfirst, all.data() + at, std::size_t(cells) * sizeof(E));
      at += std::size_t(cells) * sizeof(E);
    });
  }
  if (at != all.size()) throw Error("gather_owned: the ranks' blocks do not add up to the box");
  return global;
}

}  // namespace lbm::parallel
