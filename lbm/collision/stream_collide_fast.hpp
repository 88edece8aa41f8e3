/// \brief The optimised stream-collide kernels: the same cell collision as the reference
/// (collision/cell_collision.hpp), with streaming laid out for the memory system.
///
/// Three streaming patterns over the structure-of-arrays populations:
///  - kPull:   two lattices, g_i(x) = A_i(x - c_i) -> B_i(x) (the reference's pattern, vectorised);
///  - kAAEven: one lattice in place (the AA pattern, Bailey et al. 2009): every cell reads its own
///             19 slots and writes its post-collision population i into its own slot opposite(i);
///  - kAAOdd:  reads g_i(x) from slot opposite(i) of x - c_i and writes the post-collision
///             population i into slot i of x + c_i.
/// In both AA steps a cell reads and writes the same 19 addresses, which no other cell touches, so
/// one population set suffices and the cache lines are read before they are written (no
/// write-allocate traffic): 2 x 19 x sizeof(T) bytes per cell update. Each row (inside the
/// caller's ActiveRows, so solid corners and gas far from the liquid cost nothing) is cut into runs
/// of fluid cells, which go through an `omp simd` loop along x with no branch per cell (the 19
/// streams are contiguous in x; a run's rest, under one vector, is a masked vector over a window
/// inside the row); interface cells (their fill, overburden) and, in the pull and odd AA steps,
/// the two end cells of a row (whose x-neighbours wrap periodically) are gathered V at a time
/// into a CellBatch and go through the same vectorised code; walls and gas are skipped and their
/// slots left as they are. (A byte flag read inside the vector loop made GCC
/// pick 64 lanes, longer than a row, and the loop ran scalar: docs/performance.md.)
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "lbm/collision/cell_collision.hpp"
#include "lbm/collision/stream_collide.hpp"
#include "lbm/core/types.hpp"
#include "lbm/field/active_rows.hpp"
#include "lbm/field/flag_field.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

enum class Streaming { kPull, kAAEven, kAAOdd };

namespace detail {

/// The 19 read and write streams of one row (or one cell), indexed by x. A const object, so
/// the compiler sees that the pointers do not change inside the vectorised loop.
template <Real T>
struct Streams {
  T* in[D3Q19::Q];
  T* out[D3Q19::Q];
  const T* tau_in;  ///< the previous tau (Extras::kTau), same indexing
  T* tau_out;       ///< the tau used (Extras::kTau)
};

/// What a sweep reads and writes per cell beyond the populations: nothing, tau (kept per cell for
/// lagged solves and snapshots: read and written in the vectorised loop), or everything (outputs,
/// source memory: the general path).
enum class Extras { kNone, kTau, kAll };

/// The streams of row (y, z) of pattern S. `xm`/`xp` map a direction's x-shift -c_x / +c_x to the
/// offset added to the row base: the shift itself for the interior (indexed by x), the wrapped
/// absolute x of one end cell (indexed by 0).
template <Real T, Streaming S, class RowOf, class XShift>
inline Streams<T> make_streams(const PdfField<T>* src, PdfField<T>& dst, const T* tau_in, T* tau_out, index_t base,
                               RowOf row_of, XShift xs) {
  using L = D3Q19;
  Streams<T> st;
  st.tau_in = tau_in ? tau_in + base + xs(0) : nullptr;
  st.tau_out = tau_out ? tau_out + base + xs(0) : nullptr;
  for (int i = 0; i < L::Q; ++i) {
    const auto& c = L::c[i];
    const int o = L::opposite(i);
    if constexpr (S == Streaming::kPull) {
      st.in[i] = const_cast<T*>(src->dir(i)) + row_of(-c[1], -c[2]) + xs(-c[0]);
      st.out[i] = dst.dir(i) + base + xs(0);
    } else if constexpr (S == Streaming::kAAEven) {
      st.in[i] = dst.dir(i) + base + xs(0);
      st.out[i] = dst.dir(o) + base + xs(0);
    } else {
      st.in[i] = dst.dir(o) + row_of(-c[1], -c[2]) + xs(-c[0]);
      st.out[i] = dst.dir(i) + row_of(c[1], c[2]) + xs(c[0]);
    }
  }
  return st;
}

/// Per-cell inputs beyond the populations, as pointers that may be null.
template <Real T>
struct FastInputs {
  const std::uint8_t* flags;
  const T* fill;        ///< interface fill (free surface)
  const T* overburden;  ///< interface pressure floor (free surface)
  const T* tau_prev;    ///< lagged solves
  StepOutputs<T> out;
};

/// One cell: reads st.in[i][x] (i = 0..18), collides, writes its post-collision population i to
/// st.out[i][x] if `store` (a masked lane of a run's last vector writes nothing). Returns the clip
/// code (CellCollision::clip).
template <Real T, Extras E, bool Rot, class Collision, class Rheology>
LBM_INLINE LaneInt<T> fast_cell(const Streams<T>& st, index_t x, index_t n, bool interface, const FastInputs<T>& a,
                                const CollisionConstants<T>& k, const Collision& collision, const Rheology& rheology,
                                T px, T py, bool store = true) {
  using L = D3Q19;
  T f[L::Q], post[L::Q];
  unroll<0, L::Q>([&](auto i) LBM_INLINE_LAMBDA { f[i] = st.in[i][x]; });
  if (!interface) f[0] -= k.rest_shift;
  T weight = T(1), p_floor = k.p_min, c_mem = k.stress_correction, tau_prev = T(0);
  if constexpr (E == Extras::kTau) tau_prev = st.tau_in[x];
  if constexpr (E == Extras::kAll) {
    if (interface && a.fill) weight = a.fill[n];
    if (interface && a.overburden) p_floor = std::max(k.p_min, a.overburden[n]);
    if (a.tau_prev) tau_prev = a.tau_prev[n];
  }
  const CellCollision<T> r =
      collide_cell<T, Rot>(f, post, n, interface, weight, p_floor, c_mem, tau_prev, k, collision, rheology, px, py);
  if (store) {
    unroll<0, L::Q>([&](auto i) LBM_INLINE_LAMBDA { st.out[i][x] = post[i]; });
    if constexpr (E == Extras::kTau) st.tau_out[x] = r.tau;
  }
  if constexpr (E == Extras::kAll) {
    if (!store) return r.clip;
    const T kp = T(1) - T(0.5) * r.wp;
    if (a.out.tau) a.out.tau[n] = r.tau;
    if (a.out.shear_rate) a.out.shear_rate[n] = shear_rate_from_stress(r.Q, r.rho, r.tau);
    if (a.out.pressure) a.out.pressure[n] = r.P_raw;
    if (a.out.stress) {
      const T s = -kp;
      T* o = a.out.stress + 6 * n;
      for (int d = 0; d < 6; ++d) o[d] = s * r.dev[d];
    }
  }
  return r.clip;
}

/// Cells that cannot go through a run's contiguous vector (interface cells; the wrapped end cells
/// of a periodic row in the pull and odd AA steps) are gathered, V at a time, into this buffer,
/// collided there by the same vectorised loop, and their results scattered back. Deferring them
/// within the sweep is safe: every cell reads and writes only slots that no other cell touches in
/// the same sweep (the pull reads A and writes its own cell of B; AA as above).
template <Real T, int V>
struct CellBatch {
  static constexpr int Q = D3Q19::Q;
  alignas(64) T in[Q][V];
  alignas(64) T out[Q][V];
  alignas(64) T tau_in[V];
  alignas(64) T tau_out[V];
  alignas(64) T px[V];  ///< the cells' box coordinates x, y (a rotating frame's body force)
  alignas(64) T py[V];
  T* dst[Q][V];
  T* tau_dst[V];
  index_t n[V];
  int count = 0;

  /// Queues cell `n` at box coordinates (x, y), whose streams are `s` at index `at`; returns true
  /// when the batch is full.
  LBM_INLINE bool add(const Streams<T>& s, index_t at, index_t cell, int x, int y) {
    const int l = count++;
    for (int i = 0; i < Q; ++i) in[i][l] = s.in[i][at], dst[i][l] = s.out[i] + at;
    tau_in[l] = s.tau_in ? s.tau_in[at] : T(0);
    tau_dst[l] = s.tau_out ? s.tau_out + at : nullptr;
    n[l] = cell, px[l] = T(x), py[l] = T(y);
    return count == V;
  }
};

/// Collides the queued cells (all lanes run; the unused ones repeat lane 0 and store nothing) and
/// scatters their populations (and tau) to where they belong; adds their clip codes to `c`.
template <Real T, Extras E, bool Rot, int V, class Collision, class Rheology>
void flush_batch(CellBatch<T, V>& b, bool interface, const FastInputs<T>& a, const CollisionConstants<T>& k,
                 const Collision& collision, const Rheology& rheology, std::int64_t (&c)[5]) {
  constexpr int Q = D3Q19::Q;
  if (b.count == 0) return;
  for (int l = b.count; l < V; ++l) {
    for (int i = 0; i < Q; ++i) b.in[i][l] = b.in[i][0];
    b.tau_in[l] = b.tau_in[0], b.n[l] = b.n[0], b.px[l] = b.px[0], b.py[l] = b.py[0];
  }
  Streams<T> sb;
  for (int i = 0; i < Q; ++i) sb.in[i] = b.in[i], sb.out[i] = b.out[i];
  sb.tau_in = b.tau_in, sb.tau_out = b.tau_out;
  const LaneInt<T> count = b.count;
  // Lane-wide integers only in the loop (rheology/bounds.hpp: LaneInt).
  LaneInt<T> run_min = 0, run_max = 0, run_uny = 0, run_ill = 0;
#pragma omp simd simdlen(V) reduction(+ : run_min, run_max, run_uny, run_ill)
  for (LaneInt<T> l = 0; l < V; ++l) {
    const bool mine = l < count;
    const LaneInt<T> clip =
        fast_cell<T, E, Rot>(sb, l, b.n[l], interface, a, k, collision, rheology, b.px[l], b.py[l], mine);
    run_min += mine && (clip & 3) == 1, run_max += mine && (clip & 3) >= 2, run_uny += mine && (clip & 3) == 3;
    run_ill += mine && clip >= 4;
  }
  for (int l = 0; l < count; ++l) {
    for (int i = 0; i < Q; ++i) *b.dst[i][l] = b.out[i][l];
    if constexpr (E == Extras::kTau) *b.tau_dst[l] = b.tau_out[l];
  }
  c[0] += run_min, c[1] += run_max, c[2] += run_uny, c[3] += count, c[4] += run_ill;
  b.count = 0;
}

template <Real T, Streaming S, Extras E, bool Rot, class Collision, class Rheology>
ClipCounts fast_sweep(const PdfField<T>* src, PdfField<T>& dst, const ActiveRows& ranges, const FastInputs<T>& a,
                      const CollisionConstants<T>& k, const Collision& collision, const Rheology& rheology) {
  const Grid& g = dst.grid();
  const int rows = g.ny * g.nz;
  constexpr int V = 64 / sizeof(T);  // lanes of one 512-bit vector
  std::int64_t at_min = 0, at_max = 0, unyielded = 0, updated = 0, ill = 0;
#pragma omp parallel reduction(+ : at_min, at_max, unyielded, updated, ill) if (g.size() > 4096)
  {
    // Per thread: the queued interface cells (every input and output) and wrapped end cells.
    CellBatch<T, V> interface_batch, end_batch;
    std::int64_t batched[5] = {0, 0, 0, 0, 0};
#pragma omp for schedule(static) nowait
    for (int row = 0; row < rows; ++row) {
      const int lo = ranges.lo(row), hi = ranges.hi(row);
      if (hi < lo) continue;
      const int y = row % g.ny, z = row / g.ny;
      const index_t base = index_t(row) * g.nx;
      const std::uint8_t* flags = a.flags + base;
      // Row base of the cell at (y + dy, z + dz).
      auto row_of = [&](int dy, int dz) {
        return index_t(g.nx) * (Grid::wrap_near(y + dy, g.ny) + index_t(g.ny) * Grid::wrap_near(z + dz, g.nz));
      };
      // Interior streams, indexed by x (valid for 1 <= x <= nx - 2).
      const Streams<T> st =
          make_streams<T, S>(src, dst, a.tau_prev, a.out.tau, base, row_of, [](int shift) { return index_t(shift); });
      // One cell queued for a batch: an interface cell, or an end cell of the row, whose
      // x-neighbours wrap periodically (streams for that one cell).
      auto single = [&](int x, bool interface) {
        const bool end = x == 0 || x == g.nx - 1;
        const Streams<T> se =
            end ? make_streams<T, S>(src, dst, a.tau_prev, a.out.tau, base, row_of,
                                     [&](int shift) { return index_t(Grid::wrap_near(x + shift, g.nx)); })
                : st;
        const index_t at = end ? 0 : x;
        if (interface) {
          if (interface_batch.add(se, at, base + x, x, y))
            flush_batch<T, Extras::kAll, Rot>(interface_batch, true, a, k, collision, rheology, batched);
        } else if (end_batch.add(se, at, base + x, x, y)) {
          flush_batch<T, E, Rot>(end_batch, false, a, k, collision, rheology, batched);
        }
      };
      // The even AA step reads and writes the cell's own slots only: its end cells need no wrap.
      constexpr bool local = S == Streaming::kAAEven;
      const int first_vec = local ? 0 : 1, last_vec = local ? g.nx - 1 : g.nx - 2;
      const int interior_hi = std::min(hi, last_vec);
      for (int x = lo; x <= hi;) {
        const std::uint8_t flag = flags[x];
        if (!(flag & kLiquid)) {  // wall or gas: not collided, its slots untouched
          ++x;
          continue;
        }
        if ((flag & kInterface) || x < first_vec || x > last_vec) {
          single(x, flag & kInterface);
          ++x;
          continue;
        }
        // A run of fluid cells inside the row: whole vectors of V cells, no branch per cell.
        int end = x;
        while (end < interior_hi && (flags[end + 1] & kFluid)) ++end;
        const int whole_end = x + (end - x + 1) / V * V;  // one past the last whole vector
        // Lane-wide integers only (rheology/bounds.hpp: LaneInt), the loop index too.
        LaneInt<T> run_min = 0, run_max = 0, run_uny = 0, run_ill = 0;
        // One vector: the V cells from x0, of which those in [from, to] are collided and stored
        // (all of them unless Masked). A loop of exactly V lanes, so that GCC makes it one vector
        // with no remainder loop.
        using Lane = LaneInt<T>;
        const T ty = T(y);  // converted here: an int converted inside the loop is a 32-bit lane too
        auto vector = [&]<bool Masked>(Lane x0, Lane from, Lane to) LBM_INLINE_LAMBDA {
#pragma omp simd simdlen(V) reduction(+ : run_min, run_max, run_uny, run_ill)
          for (Lane l = 0; l < V; ++l) {
            const Lane c = x0 + l;
            const bool mine = !Masked || (c >= from && c <= to);
            const LaneInt<T> clip =
                fast_cell<T, E, Rot>(st, c, base + c, false, a, k, collision, rheology, T(c), ty, mine);
            run_min += mine && (clip & 3) == 1, run_max += mine && (clip & 3) >= 2;
            run_uny += mine && (clip & 3) == 3, run_ill += mine && clip >= 4;
          }
        };
        for (int x0 = x; x0 < whole_end; x0 += V) vector.template operator()<false>(x0, x0, x0 + V - 1);
        // The rest (fewer than V cells): one more vector over a window of V cells inside the row
        // that ends on the run's last cell, storing only the rest's lanes. The other lanes read
        // valid slots (cells done already, walls, gas) and store nothing; so every cell is
        // collided exactly once and the in-place steps stay correct. Rows shorter than V: one by one.
        if (whole_end <= end) {
          const int w0 = std::max(first_vec, end - V + 1);
          if (w0 + V - 1 <= last_vec) {
            vector.template operator()<true>(w0, whole_end, end);
          } else {
            for (int c = whole_end; c <= end; ++c) {
              const LaneInt<T> clip =
                  fast_cell<T, E, Rot>(st, c, base + c, false, a, k, collision, rheology, T(c), T(y));
              run_min += (clip & 3) == 1, run_max += (clip & 3) >= 2, run_uny += (clip & 3) == 3, run_ill += clip >> 2;
            }
          }
        }
        at_min += run_min, at_max += run_max, unyielded += run_uny, updated += end - x + 1, ill += run_ill;
        x = end + 1;
      }
    }
    flush_batch<T, Extras::kAll, Rot>(interface_batch, true, a, k, collision, rheology, batched);
    flush_batch<T, E, Rot>(end_batch, false, a, k, collision, rheology, batched);
    at_min += batched[0], at_max += batched[1], unyielded += batched[2], updated += batched[3], ill += batched[4];
  }
  return {at_min, at_max, unyielded, updated, ill};
}

}  // namespace detail

/// One fused stream-collide sweep of the pattern `S` (kPull: src -> dst; AA: dst in place, src
/// unused) over the cells inside `ranges`. Arguments as for stream_collide_reference; the runs of
/// fluid cells are vectorised unless outputs or the source memory are asked for (tau kept per cell
/// is read and written in the vectorised loop).
template <Streaming S, Real T, class Collision, class Rheology>
ClipCounts stream_collide_fast(std::type_identity_t<const PdfField<T>>* src, PdfField<T>& dst, const FlagField& flags,
                               const ActiveRows& ranges, const Collision& collision, const Rheology& rheology,
                               const KernelParams& p, std::type_identity_t<const T>* tau_prev,
                               const StepOutputs<T>& out, std::type_identity_t<const T>* fill = nullptr,
                               std::type_identity_t<const T>* overburden = nullptr) {
  const CollisionConstants<T> k = collision_constants<T>(p, p.guo_second_moment);
  const detail::FastInputs<T> a{flags.data(), fill, overburden, tau_prev, out};
  // Fill and overburden concern interface cells only, which always take the one-by-one path with
  // every input; the runs of fluid cells need the general path only for the per-cell extras.
  using detail::Extras;
  const bool all = out.shear_rate || out.pressure || out.stress || (!tau_prev != !out.tau);
  // A grain law's solve is fixed before the sweep (rheology/relaxation.hpp: FixedSolve), so that
  // the vectorised loop does not branch on it.
  return with_fixed_solve(rheology, [&](const auto& law) {
    auto sweep = [&]<bool Rot>() {
      if (all) return detail::fast_sweep<T, S, Extras::kAll, Rot>(src, dst, ranges, a, k, collision, law);
      if (tau_prev) return detail::fast_sweep<T, S, Extras::kTau, Rot>(src, dst, ranges, a, k, collision, law);
      return detail::fast_sweep<T, S, Extras::kNone, Rot>(src, dst, ranges, a, k, collision, law);
    };
    // A rotating frame's body force depends on each cell's position: its own instantiation, so
    // that the lab frame's kernel does not compute it.
    return p.body.rotating() ? sweep.template operator()<true>() : sweep.template operator()<false>();
  });
}

}  // namespace lbm
