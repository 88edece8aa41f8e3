/// \brief The ranks of a run and what they say to each other: MPI when lbm_drum was started by
/// an MPI launcher (mpirun), one rank with no MPI at all otherwise.
///
/// The same binary runs both ways: `Session` initialises MPI only if the launcher's variables are
/// in the environment (a plain `lbm_drum` never touches MPI), and a build without MPI (CMake found
/// none) has only the one-rank path. Everything the parallel code sends goes through this class:
/// neighbour exchanges of bytes, sums of counts, order-independent sums of doubles (ExactSum),
/// maxima, and the gathers and broadcasts of output and checkpoints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lbm/core/exact_sum.hpp"

namespace lbm::parallel {

class Communicator {
 public:
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool parallel() const { return size_ > 1; }
  bool root() const { return rank_ == 0; }

  /// Sends `send` to rank `dest` and receives `recv_bytes` into `recv` from rank `source`.
  void sendrecv(const void* send, std::size_t send_bytes, int dest, void* recv, std::size_t recv_bytes, int source,
                int tag) const;
  std::int64_t sum(std::int64_t v) const;
  ExactSum sum(const ExactSum& v) const;
  double max(double v) const;
  double min(double v) const;
  /// Logical or over ranks.
  bool any(bool v) const { return sum(std::int64_t(v)) > 0; }
  /// Concatenation of every rank's bytes, in rank order, on the root (empty elsewhere);
  /// `sizes` receives each rank's count there.
  std::vector<char> gather(const void* data, std::size_t bytes, std::vector<std::size_t>* sizes = nullptr) const;
  void broadcast(void* data, std::size_t bytes) const;
  void barrier() const;
  /// Ends every rank of the run with this exit code (an error on one rank must not leave the
  /// others waiting forever).
  [[noreturn]] void abort(int code) const;

  /// Bytes this rank has sent through sendrecv so far (the halo traffic, docs/scaling.md).
  std::size_t bytes_sent() const { return sent_; }

 private:
  friend class Session;
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
  mutable std::size_t sent_ = 0;
};

/// The first error of the ranks, in rank order, on every rank (empty: no rank had one); `mine`
/// is this rank's (empty: none); collective. An error on one rank must stop them all, with its
/// reason, rather than leave the others waiting.
inline std::string first_error(const Communicator& comm, const std::string& mine) {
  std::vector<std::size_t> sizes;
  const std::vector<char> all = comm.gather(mine.data(), mine.size(), &sizes);
  std::string error;
  std::size_t at = 0;
  for (std::size_t r = 0; r < sizes.size() && error.empty(); at += sizes[r], ++r)
    if (sizes[r]) error.assign(all.data() + at, sizes[r]);
  std::int64_t n = std::int64_t(error.size());
  comm.broadcast(&n, sizeof n);
  error.resize(std::size_t(n));
  comm.broadcast(error.data(), error.size());
  return error;
}

/// MPI for the lifetime of main(): initialised if the process was started by an MPI launcher,
/// finalised at the end. world() is the run's communicator (one rank without a launcher).
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  static const Communicator& world();
  /// True if this build has MPI (CMake found it).
  static bool built_with_mpi();
};

}  // namespace lbm::parallel
