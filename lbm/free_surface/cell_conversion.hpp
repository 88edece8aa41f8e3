/// \brief Cell conversions after stream-collide, with refilling and excess-mass redistribution,
/// in this order (Koerner et al., J. Stat. Phys. 121 (2005) 179; Thuerey, PhD thesis, Erlangen
/// 2007; the choices of waLBerla's and OpenLB's free-surface modules, our own code):
///  1. mark: interface -> fluid if m > (1 + kappa) rho or it has no gas neighbour; interface -> gas
///     if m < -kappa rho, or it has no fluid neighbour. A cell with no fluid neighbour (a sheet or
///     a droplet one cell thin, a film on a wall) carries no resolved flow: its mass can leave only
///     through other such cells, so gravity accelerates it in place (a droplet of the cataracting
///     drum reached ten times the wall speed before the run blew up), and at a wall its density
///     and momentum bounce between the bounce-back and the gas reconstruction with nothing to damp
///     them (the collision conserves both). OpenLB drops such cells likewise (its "lonely" cells);
///  2. close the interface: gas neighbours of a filling cell become interface; an emptying cell
///     next to a filling one stays interface; fluid neighbours of an emptying cell become interface;
///  3. refill new interface cells from gas with the equilibrium of the mean density and velocity of
///     their liquid neighbours plus the mean non-equilibrium part of those neighbours (waLBerla's
///     EquilibriumAndNonEquilibriumRefilling): a mu(I) cell must not start stress-free;
///  4. apply the new states; a filled cell keeps rho and gives away m - rho, an emptied one gives
///     away m;
///  5. each converting cell shares its excess equally among its links to cells that are interface
///     cells after the step, which add it to m: their fill changes, not their density. A fluid
///     cell never takes excess mass, since its mass is its density and a share there is a pressure
///     pulse: the deficit of a nearly empty cell enclosed between the wall and the surface (-rho)
///     taken from its 3-5 fluid neighbours' densities made density excursions of 0.3-0.65 at the
///     drum's contact lines (docs/stability.md). Interface-only sharing is the choice of Koerner et
///     al. (2005), Pohl (PhD thesis, Erlangen 2008) and Thuerey (2007). A converting cell with no
///     interface cell among its neighbours after the step, and a cell with no liquid neighbour at
///     all, put their excess (or mass) into a pool that every interface cell of the box shares
///     equally (summed exactly in a fixed order; on ranks over all of them). Only when the box has
///     no interface cell left to share the pool does a cell keep its state and its mass: nothing
///     is lost.
/// Every pass is a gather (a cell writes only itself), so the result does not depend on threads.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "lbm/boundary/link_list.hpp"
#include "lbm/boundary/wall_sweep.hpp"
#include "lbm/collision/equilibrium.hpp"
#include "lbm/collision/moments.hpp"
#include "lbm/core/exact_sum.hpp"
#include "lbm/field/box_placement.hpp"
#include "lbm/field/cell_loops.hpp"
#include "lbm/field/flag_field.hpp"
#include "lbm/field/pdf_field.hpp"
#include "lbm/free_surface/cell_types.hpp"
#include "lbm/lattice/d3q19.hpp"

namespace lbm {

namespace detail {

/// Cells of `list` for which keep(n), in the order of `list` (serial: the order is the threads').
template <class Keep>
void select_cells(const std::vector<index_t>& list, std::vector<index_t>& out, Keep&& keep) {
  out.clear();
  for (index_t n : list)
    if (keep(n)) out.push_back(n);
}

/// The refilled populations of one new interface cell from the `count` liquid neighbours it
/// averages (their stored populations `nb`, their fill weights `weight`, their box coordinates
/// x, y `xy`): the mean equilibrium plus the mean non-equilibrium part. Out of line and on plain
/// arrays, so that every layout of the populations runs this same code (GCC fuses multiply-adds
/// per inlined copy, -ffp-contract=fast, and a copy inlined into another caller changes the last
/// bits).
template <Real T>
[[gnu::noinline]] void refilled_populations(const T (*nb)[D3Q19::Q], const double* weight, const int (*xy)[2],
                                            int count, const BodyForce& body, T (&out)[D3Q19::Q]) {
  using L = D3Q19;
  double rho_sum = 0, u_sum[3] = {0, 0, 0}, neq[L::Q] = {};
  for (int k = 0; k < count; ++k) {
    const Macro m = macro_of(nb[k], weight[k], body, xy[k][0], xy[k][1]);
    const double usq = m.ux * m.ux + m.uy * m.uy + m.uz * m.uz;
    for (int i = 0; i < L::Q; ++i)
      neq[i] += double(nb[k][i]) - equilibrium_shifted<double>(i, m.rho - 1.0, m.rho, m.ux, m.uy, m.uz, usq);
    rho_sum += m.rho, u_sum[0] += m.ux, u_sum[1] += m.uy, u_sum[2] += m.uz;
  }
  const double rho = rho_sum / count, ux = u_sum[0] / count, uy = u_sum[1] / count, uz = u_sum[2] / count;
  const double usq = ux * ux + uy * uy + uz * uz;
  for (int i = 0; i < L::Q; ++i)
    out[i] = T(equilibrium_shifted<double>(i, rho - 1.0, rho, ux, uy, uz, usq) + neq[i] / count);
}

/// CellConversion::refill: each new interface cell from its liquid neighbours (refilled_populations).
template <class Pdf, Real T = typename Pdf::value_type>
void refill_cells(Pdf& f, const FlagField& flags, const FreeSurfaceFields<T>& fs, const BodyForce& body) {
  using L = D3Q19;
  const Grid& g = f.grid();
  const auto& conv = fs.conv;
  for_each_listed(fs.touched_cells, [&](index_t n) {
    if (conv[std::size_t(n)] != kGasToInterface) return;
    T nb_pops[L::Q - 1][L::Q];
    double weight[L::Q - 1];
    int xy[L::Q - 1][2];
    int count = 0;
    const auto [x, y, z] = g.coords(n);
    for_each_neighbour(g, x, y, z, [&](int i, index_t nb) {
      if (!(flags[nb] & kLiquid) || conv[std::size_t(nb)] == kInterfaceToGas) return;
      for (int k = 0; k < L::Q; ++k) nb_pops[count][k] = f(nb, k);
      weight[count] = (flags[nb] & kInterface) ? double(fs.fill[std::size_t(nb)]) : 1.0;
      xy[count][0] = Grid::wrap_near(x + L::c[i][0], g.nx), xy[count][1] = Grid::wrap_near(y + L::c[i][1], g.ny);
      ++count;
    });
    T out[L::Q];
    refilled_populations<T>(nb_pops, weight, xy, count, body, out);
    for (int i = 0; i < L::Q; ++i) f(n, i) = out[i];
  });
}

}  // namespace detail

/// One step's conversions, pass by pass (the numbered steps above). Only interface cells start a
/// conversion, and every later pass reads or writes only the cells that convert and their
/// neighbours. So the passes run over two lists: the interface cells (fs.interface_cells, one scan
/// of the active ranges' flag bytes, made at the start of the step) and, when something converts,
/// the "touched" cells (the converting cells and their neighbours). The bulk of the liquid is not
/// visited: a fluid cell's mass is its density (FreeSurfaceSolver::mass), which is not stored.
/// convert_cells() runs the passes in order; each is public so that a test can run the passes
/// before it and check its own result.
template <Real T, class Pdf = PdfField<T>>
class CellConversion {
 public:
  CellConversion(Pdf& f, FlagField& flags, FreeSurfaceFields<T>& fs, const FreeSurfaceParams& params,
                 const BodyForce& body, const BoxPlacement& box = {}, const GlobalSum* global = nullptr)
      : f_(f), flags_(flags), fs_(fs), body_(body), box_(box), global_(global), g_(f.grid()), kappa_(params.kappa) {}

  /// 1. Marks each interface cell kInterfaceToFluid, kInterfaceToGas or kKeep into fs.conv and
  ///    lists the marked ones (fs.marked). Returns whether any cell converts.
  bool mark() {
    for_each_listed(
        surface(),
        [&](index_t n) {
          std::uint8_t around = 0;  // the flag bits of the neighbours, or-ed
          neighbours(n, [&](int, index_t nb) { around |= flags_[nb]; });
          const bool gas = around & kGas, liquid = around & kLiquid, fluid = around & kFluid;
          const double m = fs_.mass[std::size_t(n)], rho = cell_density_double(f_, n);
          fs_.conv[std::size_t(n)] = kKeep;
          if (m > (1 + kappa_) * rho || !gas)
            fs_.conv[std::size_t(n)] = kInterfaceToFluid;
          else if (m < -kappa_ * rho || !liquid || !fluid)
            fs_.conv[std::size_t(n)] = kInterfaceToGas;
        },
        128);  // 18 neighbours and a density per cell: worth two threads from a few hundred cells
    detail::select_cells(surface(), fs_.marked, [&](index_t n) { return fs_.conv[std::size_t(n)] != kKeep; });
    return !fs_.marked.empty();
  }

  /// The common step, when nothing converts: the interface cells take their share of the pool
  /// (on ranks another rank's cells may have put mass into it) and their fills follow the masses.
  void settle_without_conversions() {
    double pool_share = 0;
    if (global_) {
      std::int64_t kept_interface = 0;
      for (index_t n : surface()) kept_interface += owned(n);
      ExactSum sums[1];
      std::int64_t c[2] = {0, kept_interface};
      (*global_)(sums, c);
      if (c[0] && c[1] && sums[0].valid()) pool_share = sums[0].value() / double(c[1]);
    }
    if (pool_share != 0.0)
      for_each_listed(surface(), [&](index_t n) {
        fs_.mass[std::size_t(n)] += pool_share;
        update_fill(n);
      });
    else
      for_each_listed(surface(), [&](index_t n) { update_fill(n); });
  }

  /// The touched cells: the marked cells and their neighbours, each once, in index order
  /// (fs.touched_cells, flagged in fs.touched).
  void touch_neighbourhood() {
    auto& near = fs_.touched_cells;
    near.clear();
    auto touch = [&](index_t n) {
      if (!fs_.touched[std::size_t(n)]) fs_.touched[std::size_t(n)] = 1, near.push_back(n);
      neighbours(n, [&](int, index_t nb) {
        if (!fs_.touched[std::size_t(nb)]) fs_.touched[std::size_t(nb)] = 1, near.push_back(nb);
      });
    };
    for (index_t n : fs_.marked) touch(n);
    std::sort(near.begin(), near.end());
  }

  /// 2. Closes the interface: gas next to a filling cell becomes interface (kGasToInterface) and
  ///    an emptying cell next to a filling one stays (kKeep); then fluid next to an emptying cell
  ///    becomes interface (kFluidToInterface).
  void close_interface() {
    const auto& near = fs_.touched_cells;
    // Written into the high bits first, so the pass reads only the marks of pass 1.
    constexpr std::uint8_t kNew = 0x10;
    for_each_listed(near, [&](index_t n) {
      const std::uint8_t fl = flags_[n], c = fs_.conv[std::size_t(n)];
      if (!(fl & kGas) && c != kInterfaceToGas) return;
      bool filling = false;
      neighbours(
          n, [&](int, index_t nb) { filling = filling || (fs_.conv[std::size_t(nb)] & 0x0f) == kInterfaceToFluid; });
      if (filling) fs_.conv[std::size_t(n)] = std::uint8_t(kNew | ((fl & kGas) ? kGasToInterface : kKeep));
    });
    for_each_listed(near, [&](index_t n) {
      if (fs_.conv[std::size_t(n)] & kNew) fs_.conv[std::size_t(n)] &= 0x0f;
    });
    for_each_listed(near, [&](index_t n) {
      if (!(flags_[n] & kFluid)) return;
      bool emptying = false;
      neighbours(n, [&](int, index_t nb) { emptying = emptying || fs_.conv[std::size_t(nb)] == kInterfaceToGas; });
      if (emptying) fs_.conv[std::size_t(n)] = kFluidToInterface;
    });
  }

  /// 3. Refills each new interface cell from gas: the equilibrium of its liquid neighbours' mean
  ///    density and velocity (those not emptying), plus their mean non-equilibrium part.
  void refill() { detail::refill_cells(f_, flags_, fs_, body_); }

  /// 4. Which cells are interface cells after the step (fs.after, the receivers of excess mass),
  ///    and each converting cell's share per receiver (fs.share). Receivers are counted and
  ///    gathered with this same predicate, evaluated once before anything changes, so every share
  ///    lands exactly once. A converting cell with no receiver is marked for the pool (kPooled), and
  ///    an emptying one with no liquid neighbour at all for gas (kIsolatedToGas).
  void share_excess() {
    for_each_listed(fs_.touched_cells, [&](index_t n) {
      const std::uint8_t fl = flags_[n], c = fs_.conv[std::size_t(n)];
      fs_.after[std::size_t(n)] = ((fl & kInterface) && c == kKeep) || ((fl & kGas) && c == kGasToInterface) ||
                                  ((fl & kFluid) && c == kFluidToInterface);
    });
    for_each_listed(fs_.marked, [&](index_t n) {
      const std::uint8_t c = fs_.conv[std::size_t(n)];
      if (c != kInterfaceToFluid && c != kInterfaceToGas) return;  // undone when closing the interface
      int receivers = 0;
      bool liquid = false;
      neighbours(n, [&](int, index_t nb) {
        receivers += fs_.after[std::size_t(nb)];
        liquid = liquid || (flags_[nb] & kLiquid);
      });
      const double m = fs_.mass[std::size_t(n)];
      const double excess = c == kInterfaceToFluid ? m - cell_density_double(f_, n) : m;
      if (receivers == 0) {
        fs_.conv[std::size_t(n)] =
            (c == kInterfaceToGas && !liquid) ? std::uint8_t(kIsolatedToGas) : std::uint8_t(c | kPooled);
        fs_.share[std::size_t(n)] = 0.0;
        return;
      }
      fs_.share[std::size_t(n)] = excess / receivers;
    });
  }

  /// The pool: the masses of isolated cells and the excess of converting cells without a receiver,
  /// summed exactly over the owned cells (on ranks over all of them), and the share of it for each
  /// interface cell after the step. With no interface cell left, the pooled cells keep their state
  /// and their mass and the share is 0.
  double pool_share() {
    ExactSum pool_sum[1];
    std::int64_t pooled_after[2] = {0, 0};  // pooled cells, interface cells after the step
    std::int64_t &pooled = pooled_after[0], &interface_after = pooled_after[1];
    for (index_t n : surface()) {
      if (!owned(n)) continue;
      const std::uint8_t c = fs_.conv[std::size_t(n)];
      const double m = fs_.mass[std::size_t(n)];
      if (c == kIsolatedToGas) pool_sum[0].add(m), ++pooled;
      if (c & kPooled) pool_sum[0].add((c & 0x0f) == kInterfaceToFluid ? m - cell_density_double(f_, n) : m), ++pooled;
      interface_after += c == kKeep;  // a kept interface cell (a filling one becomes fluid)
    }
    for (index_t n : fs_.touched_cells)
      interface_after +=
          owned(n) && (fs_.conv[std::size_t(n)] == kGasToInterface || fs_.conv[std::size_t(n)] == kFluidToInterface);
    if (global_) (*global_)(pool_sum, pooled_after);
    // A non-finite pool (a blow-up's mass) is not shared: the cells that hold it stay for the
    // stability check to name.
    double pool = pool_sum[0].valid() ? pool_sum[0].value() : 0.0;
    if (pooled && interface_after == 0) {  // nobody to take it: those cells stay as they are
      for (index_t n : fs_.marked)
        if (fs_.conv[std::size_t(n)] == kIsolatedToGas || (fs_.conv[std::size_t(n)] & kPooled))
          fs_.conv[std::size_t(n)] = kKeep;
      pool = 0, pooled = 0;
    }
    for (index_t n : fs_.marked) fs_.conv[std::size_t(n)] &= std::uint8_t(~kPooled);
    return pooled ? pool / double(interface_after) : 0.0;
  }

  /// 5. Applies the new states (flags, a new interface cell from gas with no mass) and counts them.
  ConversionCounts apply() {
    ConversionCounts counts;
    std::int64_t kept = 0;
    const bool track = fs_.changed_at.size() > 0;
    for (index_t n : fs_.touched_cells) {
      const std::uint8_t c = fs_.conv[std::size_t(n)];
      const int own = c == kKeep && !(flags_[n] & kInterface) ? 0 : int(owned(n));  // counted (a rank's own cells)
      if (track && c != kKeep) {
        std::int32_t& last = fs_.changed_at[std::size_t(n)];
        counts.flicker += own && fs_.step - last <= kFlickerWindow;
        last = fs_.step;
      }
      if (c == kInterfaceToFluid) flags_[n] = kFluid, counts.to_fluid += own;
      if (c == kInterfaceToGas || c == kIsolatedToGas) {
        flags_[n] = kGas, counts.to_gas += own;
        // Not emptied but dropped: a cell with no fluid neighbour (rule 1).
        if (fs_.mass[std::size_t(n)] >= -kappa_ * cell_density_double(f_, n)) counts.isolated += own;
      }
      if (c == kGasToInterface) flags_[n] = kInterface, fs_.mass[std::size_t(n)] = 0.0, counts.from_gas += own;
      if (c == kFluidToInterface) flags_[n] = kInterface, counts.from_fluid += own;
      if (c == kKeep && (flags_[n] & kInterface) && !fs_.after[std::size_t(n)]) kept += own;  // an undone emptying
    }
    counts.kept_for_mass = kept;
    return counts;
  }

  /// Gathers the shares and the pool's share into the interface cells' masses and sets every
  /// fill: the touched cells, then the interface cells away from every conversion.
  void gather_masses(double pool_share) {
    for_each_listed(fs_.touched_cells, [&](index_t n) {
      const std::uint8_t fl = flags_[n], c = fs_.conv[std::size_t(n)];
      if (!(fl & kLiquid)) {
        fs_.mass[std::size_t(n)] = 0.0, fs_.fill[std::size_t(n)] = T(0);
        return;
      }
      if (fl & kFluid) {
        fs_.fill[std::size_t(n)] = T(1);
      } else {
        double gained = 0;
        if (fs_.after[std::size_t(n)]) neighbours(n, [&](int, index_t nb) { gained += fs_.share[std::size_t(nb)]; });
        if (c == kFluidToInterface) fs_.mass[std::size_t(n)] = cell_density_double(f_, n);
        fs_.mass[std::size_t(n)] += gained + pool_share;
        update_fill(n);
      }
    });
    for_each_listed(surface(), [&](index_t n) {
      if (fs_.touched[std::size_t(n)]) return;
      fs_.mass[std::size_t(n)] += pool_share;
      update_fill(n);
    });
  }

  /// Clears the marks, so that every cell outside the touched ones always reads as kept, not
  /// receiving and sharing nothing.
  void clear_marks() {
    for_each_listed(fs_.touched_cells, [&](index_t n) {
      fs_.conv[std::size_t(n)] = kKeep, fs_.after[std::size_t(n)] = 0, fs_.share[std::size_t(n)] = 0.0;
      fs_.touched[std::size_t(n)] = 0;
    });
  }

 private:
  static constexpr std::uint8_t kPooled = 0x20;

  const std::vector<index_t>& surface() const { return fs_.interface_cells; }
  template <class Fn>
  void neighbours(index_t n, Fn&& fn) const {
    const auto [x, y, z] = g_.coords(n);
    for_each_neighbour(g_, x, y, z, fn);
  }
  void update_fill(index_t n) {
    const double phi = fs_.mass[std::size_t(n)] / cell_density_double(f_, n);
    fs_.fill[std::size_t(n)] = T(std::clamp(phi, 0.0, 1.0));
  }
  /// Whether this box owns cell n (on a rank's box the pool's sums are over the owned cells).
  bool owned(index_t n) const {
    if (box_.whole()) return true;
    const auto [x, y, z] = g_.coords(n);
    return box_.owns(g_, x, y, z);
  }

  Pdf& f_;
  FlagField& flags_;
  FreeSurfaceFields<T>& fs_;
  const BodyForce body_;  // copies: a test passes temporaries
  const BoxPlacement box_;
  const GlobalSum* global_;
  const Grid& g_;
  double kappa_;
};

/// One step's conversions (the passes of CellConversion, in order).
template <class Pdf, Real T = typename Pdf::value_type>
ConversionCounts convert_cells(Pdf& f, FlagField& flags, FreeSurfaceFields<T>& fs, const FreeSurfaceParams& params,
                               const BodyForce& body, const BoxPlacement& box = {}, const GlobalSum* global = nullptr) {
  CellConversion<T, Pdf> step(f, flags, fs, params, body, box, global);
  if (!step.mark()) {
    step.settle_without_conversions();
    return {};
  }
  step.touch_neighbourhood();
  step.close_interface();
  step.refill();
  step.share_excess();
  const double pool_share = step.pool_share();
  const ConversionCounts counts = step.apply();
  step.gather_masses(pool_share);
  step.clear_marks();
  return counts;
}

}  // namespace lbm
