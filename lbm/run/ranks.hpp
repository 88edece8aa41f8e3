/// \brief The messages of a run on MPI ranks (parallel/) and what every rank does alike: the
/// root's commands to the followers (RankCommand), the pieces of a snapshot and of a checkpoint each
/// rank writes, its part of a restart, and the start-up and end-of-run lines. Which of a run's
/// steps go through them, and the followers' loop: run/stepper.hpp.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lbm/core/error.hpp"
#include "lbm/io/checkpoint.hpp"
#include "lbm/io/vti_writer.hpp"
#include "lbm/parallel/checkpoint.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/parallel/distributed.hpp"

namespace lbm::run {

enum class RankOp : std::int32_t { kStart, kStep, kCheck, kSync, kSnapshot, kCheckpoint, kStop };

struct RankCommand {
  RankOp op = RankOp::kStop;
  std::int32_t outputs = 0;  ///< kStep: the step writes its per-cell output fields
  std::int32_t code = 0;     ///< kStop: the exit status
  double speed = 1;          ///< kStep: the wall speed (spin-up)
  char name[64] = {};        ///< kSnapshot: the snapshot's file name (NAME.pvti, pieces NAME_rK.vti);
                             ///< kCheckpoint: the checkpoint's (checkpoint/NAME.h5, pieces NAME.ranks/)
};

inline RankCommand receive_command(const parallel::Communicator& c) {
  RankCommand m;
  c.broadcast(&m, sizeof m);
  return m;
}
inline void send_command(const parallel::Communicator& c, RankCommand m) { c.broadcast(&m, sizeof m); }

/// A snapshot on ranks: this rank's `arrays` (its owned block) as the piece `stem`_r<rank>.vti of
/// `dir`, and on the root `stem`.pvti over every rank's piece; collective. Returns the first
/// rank's error (empty if every piece was written; then the root writes the .pvti too, and
/// returns its error).
inline std::string write_rank_pieces(const parallel::Communicator& comm, const parallel::Block& b,
                                     const io::ImageGeometry& geo, const std::vector<io::CellArray>& arrays,
                                     const std::filesystem::path& dir, const std::string& stem) {
  auto piece_name = [&](int r) { return stem + "_r" + std::to_string(r) + ".vti"; };
  std::string error;
  try {
    io::write_vti_piece((dir / piece_name(comm.rank())).string(), geo, {b.owned_lo, b.owned_n}, arrays);
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "rank " + std::to_string(comm.rank()) + " could not write its piece";
  }
  error = parallel::first_error(comm, error);
  if (!comm.root() || !error.empty()) return error;
  std::vector<std::pair<io::PieceExtent, std::string>> pieces;
  for (int r = 0; r < comm.size(); ++r) {
    const parallel::Block rb = parallel::make_block(b.global, b.dims, r, b.width, b.cuts);
    pieces.push_back({io::PieceExtent{rb.owned_lo, rb.owned_n}, piece_name(r)});
  }
  try {
    io::write_pvti((dir / (stem + ".pvti")).string(), geo, pieces, arrays);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

/// The root's snapshot `name` on ranks: commands the followers to write their pieces, then
/// `pieces(stem)` writes its own and the .pvti (write_rank_pieces: the first rank's error, or
/// empty); throws WriteError for an error. Returns the .pvti's name, for the .pvd series.
template <class Pieces>
std::string root_snapshot(const parallel::Communicator& comm, const std::string& name, Pieces pieces) {
  const std::string stem = name.substr(0, name.rfind('.'));
  RankCommand m{RankOp::kSnapshot};
  if (stem.size() >= sizeof m.name) throw Error("snapshot name too long: " + stem);
  std::copy(stem.begin(), stem.end(), m.name);
  send_command(comm, m);
  const std::string error = pieces(stem);
  if (!error.empty()) throw WriteError(error);
  return stem + ".pvti";
}

/// The checkpoint `stem` of a run on ranks, out/checkpoint/`stem`.h5, on every rank: its piece,
/// and on the root, with `meta` (the run's values), the manifest (parallel/checkpoint.hpp);
/// collective. The followers take it on kCheckpoint, with an empty `meta`. Returns the first
/// rank's error, or empty.
template <class D>
std::string rank_checkpoint(D& d, const std::filesystem::path& out, const std::string& stem,
                            const io::Checkpoint& meta = {}) {
  return parallel::write_checkpoint((out / "checkpoint" / (stem + ".h5")).string(), d, meta);
}

/// The root's checkpoint `file` (out/checkpoint/NAME.h5) on ranks: commands the followers, then
/// writes its piece and the manifest with `meta`; throws WriteError for an error.
template <class D>
void root_checkpoint(D& d, const std::filesystem::path& out, const std::filesystem::path& file,
                     const io::Checkpoint& meta) {
  const std::string stem = file.stem().string();
  RankCommand m{RankOp::kCheckpoint};
  if (stem.size() >= sizeof m.name) throw Error("checkpoint name too long: " + stem);
  std::copy(stem.begin(), stem.end(), m.name);
  send_command(d.comm(), m);
  const std::string error = rank_checkpoint(d, out, stem, meta);
  if (!error.empty()) throw WriteError(error);
}

/// Every rank's part of a restart, on kStart: its box of the `restart` checkpoint (if any) into
/// its block; collective. Returns, on every rank, the first rank's error (empty: all read), so
/// that a rank that cannot read its box (a piece damaged since the root checked the file) stops
/// the run with the reason instead of leaving the others waiting.
template <class D>
std::string rank_restart(D& d, const std::optional<std::string>& restart) {
  if (!restart) return {};
  std::string error;
  try {
    parallel::read_checkpoint(*restart, d);
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "rank " + std::to_string(d.comm().rank()) + " could not read its box";
  }
  return parallel::first_error(d.comm(), error);
}

/// The start-up line of a run on ranks: the ranks, the cut, the root's block and `halo`, and what
/// the root gathers.
template <class D>
void print_rank_layout(const D& d, int halo, long check_every) {
  const parallel::Block& b = d.block();
  fmt::print(
      "MPI: {} ranks, the box cut {} x {} (y x z), the root's block {} x {} x {} owned cells, {} halo layers; the "
      "stability check every {} steps combines the blocks' scans, the root gathers the state at each output, each "
      "rank writes its piece of a checkpoint (docs/scaling.md)\n",
      d.comm().size(), b.dims[1], b.dims[2], b.owned_n[0], b.owned_n[1], b.owned_n[2], halo, check_every);
}

/// The end-of-run line of a run on ranks: the root's halo traffic per step and its share of the
/// run's wall time `wall_s` in the exchange (docs/scaling.md).
template <class D>
void print_rank_traffic(const D& d, double wall_s) {
  fmt::print("MPI: the root's halo exchange sent {:.3f} MB per step, {:.1f} % of the wall time in it\n",
             d.halo().bytes_per_exchange() / 1e6, wall_s > 0 ? 100 * d.exchange_seconds() / wall_s : 0.0);
}

}  // namespace lbm::run
