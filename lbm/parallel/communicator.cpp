#include "lbm/parallel/communicator.hpp"

#include <cstdlib>
#include <cstring>
#include <stdexcept>

#ifdef LBM_HAVE_MPI
#include <mpi.h>
#endif

namespace lbm::parallel {

namespace {

Communicator g_world;
bool g_started = false;

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

Session::Session() {
  if (g_started) return;
  g_started = true;
#ifdef LBM_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &g_world.size_);
  g_world.mpi_ = true;
#else
  (void)launched_by_mpi;
#endif
}

Session::~Session() {
#ifdef LBM_HAVE_MPI
  if (g_world.mpi_) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
#endif
}

const Communicator& Session::world() { return g_world; }

bool Session::built_with_mpi() {
#ifdef LBM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void Communicator::sendrecv(const void* send, std::size_t send_bytes, int dest, void* recv, std::size_t recv_bytes,
                            int source, int tag) const {
  sent_ += send_bytes;
  if (!mpi_) {
    if (dest != rank_ || source != rank_ || send_bytes != recv_bytes)
      throw std::logic_error("Communicator: a one-rank run can only send to itself");
    if (send_bytes) std::memmove(recv, send, send_bytes);
    return;
  }
#ifdef LBM_HAVE_MPI
  // Counts above 2^31 bytes would overflow MPI's int: send in chunks of 1 GiB.
  constexpr std::size_t kChunk = std::size_t(1) << 30;
  std::size_t done_s = 0, done_r = 0;
  do {
    const std::size_t s = std::min(kChunk, send_bytes - done_s), r = std::min(kChunk, recv_bytes - done_r);
    MPI_Sendrecv(static_cast<const char*>(send) + done_s, int(s), MPI_BYTE, dest, tag,
                 static_cast<char*>(recv) + done_r, int(r), MPI_BYTE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    done_s += s, done_r += r;
  } while (done_s < send_bytes || done_r < recv_bytes);
#endif
}

std::int64_t Communicator::sum(std::int64_t v) const {
#ifdef LBM_HAVE_MPI
  if (mpi_) {
    std::int64_t out = 0;
    MPI_Allreduce(&v, &out, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    return out;
  }
#endif
  return v;
}

ExactSum Communicator::sum(const ExactSum& v) const {
#ifdef LBM_HAVE_MPI
  if (mpi_) {
    // Every rank's 128-bit integer, added in rank order on every rank: exact, hence the same
    // total as the serial run's.
    const std::uint64_t mine[2] = {v.low(), v.high()};
    std::vector<std::uint64_t> all(2 * std::size_t(size_));
    MPI_Allgather(mine, 2, MPI_UINT64_T, all.data(), 2, MPI_UINT64_T, MPI_COMM_WORLD);
    ExactSum total;
    for (int r = 0; r < size_; ++r)
      total.add(ExactSum::from_words(all[2 * std::size_t(r)], all[2 * std::size_t(r) + 1]));
    return total;
  }
#endif
  return v;
}

double Communicator::max(double v) const {
#ifdef LBM_HAVE_MPI
  if (mpi_) {
    double out = 0;
    MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    return out;
  }
#endif
  return v;
}

double Communicator::min(double v) const { return -max(-v); }

std::vector<char> Communicator::gather(const void* data, std::size_t bytes, std::vector<std::size_t>* sizes) const {
  if (!mpi_) {
    if (sizes) *sizes = {bytes};
    const char* p = static_cast<const char*>(data);
    return std::vector<char>(p, p + bytes);
  }
  std::vector<char> out;
#ifdef LBM_HAVE_MPI
  // Rank by rank (point to point): no int displacement limit, and the root holds one rank's
  // piece in flight at a time besides the result.
  const std::uint64_t mine = bytes;
  std::vector<std::uint64_t> counts(static_cast<std::size_t>(size_));
  MPI_Gather(&mine, 1, MPI_UINT64_T, counts.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  constexpr std::size_t kChunk = std::size_t(1) << 30;
  if (rank_ == 0) {
    std::size_t total = 0;
    for (auto c : counts) total += c;
    out.resize(total);
    if (sizes) sizes->assign(counts.begin(), counts.end());
    std::size_t at = 0;
    for (int r = 0; r < size_; ++r) {
      const std::size_t n = counts[std::size_t(r)];
      if (r == 0) {
        if (n) std::memcpy(out.data(), data, n);
      } else {
        for (std::size_t done = 0; done < n; done += kChunk)
          MPI_Recv(out.data() + at + done, int(std::min(kChunk, n - done)), MPI_BYTE, r, 77, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE);
      }
      at += n;
    }
  } else {
    for (std::size_t done = 0; done < bytes; done += kChunk)
      MPI_Send(static_cast<const char*>(data) + done, int(std::min(kChunk, bytes - done)), MPI_BYTE, 0, 77,
               MPI_COMM_WORLD);
  }
#endif
  return out;
}

void Communicator::broadcast(void* data, std::size_t bytes) const {
#ifdef LBM_HAVE_MPI
  if (mpi_) {
    constexpr std::size_t kChunk = std::size_t(1) << 30;
    for (std::size_t done = 0; done < bytes; done += kChunk)
      MPI_Bcast(static_cast<char*>(data) + done, int(std::min(kChunk, bytes - done)), MPI_BYTE, 0, MPI_COMM_WORLD);
  }
#else
  (void)data, (void)bytes;
#endif
}

void Communicator::barrier() const {
#ifdef LBM_HAVE_MPI
  if (mpi_) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

void Communicator::abort(int code) const {
#ifdef LBM_HAVE_MPI
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace lbm::parallel
