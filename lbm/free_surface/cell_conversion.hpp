/// \brief Cell conversions after stream-collide, with refilling and excess-mass redistribution,
/// in this order (Thuerey 2007; the same choices as waLBerla's free-surface module, our own code):
///  1. mark: interface -> fluid if m > (1 + kappa) rho or it has no gas neighbour; interface -> gas
///     if m < -kappa rho or it has no liquid neighbour;
///  2. close the interface: gas neighbours of a filling cell become interface; an emptying cell
///     next to a filling one stays interface; fluid neighbours of an emptying cell become interface;
///  3. refill new interface cells from gas with the equilibrium of the mean density and velocity of
///     their liquid neighbours plus the mean non-equilibrium part of those neighbours (waLBerla's
///     EquilibriumAndNonEquilibriumRefilling): a mu(I) cell must not start stress-free;
///  4. apply the new states; a filled cell keeps rho and gives away m - rho, an emptied one gives
///     away m;
///  5. each converting cell shares its excess equally among its neighbours that are liquid after
///     the step (interface cells add it to m, fluid cells to their rest population, hence to rho).
///     An interface cell with no liquid neighbour at all (a one-cell droplet, such as a corner left
///     behind by a collapsing column) cannot move: no mass crosses its links, and gravity would
///     accelerate it in place for ever. It becomes gas and its mass is shared equally by all
///     interface cells (summed in a fixed order). Any other cell that has nowhere to put its excess
///     does not convert and keeps its mass: nothing is lost.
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

}  // namespace detail

/// Only interface cells start a conversion, and every later pass reads or writes only the cells
/// that convert and their neighbours. So the sweeps run over two lists: the interface cells (one
/// scan of the active ranges' flag bytes) and, when something converts, the "touched" cells (the
/// converting cells and their neighbours). The bulk of the liquid is not visited: a fluid cell's
/// mass is its density (FreeSurfaceSolver::mass), which is not stored.
template <Real T>
ConversionCounts convert_cells(PdfField<T>& f, FlagField& flags, FreeSurfaceFields<T>& fs,
                               const FreeSurfaceParams& params, const double accel[3], const BoxPlacement& box = {},
                               const GlobalSum* global = nullptr) {
  using L = D3Q19;
  const Grid& g = f.grid();
  auto& conv = fs.conv;
  auto& after = fs.after;
  auto& touched = fs.touched;
  const double kappa = params.kappa;
  auto neighbours = [&](index_t n, auto&& fn) {
    const auto [x, y, z] = g.coords(n);
    for_each_neighbour(g, x, y, z, fn);
  };
  auto update_fill = [&](index_t n) {
    const double phi = fs.mass[std::size_t(n)] / cell_density_double(f, n);
    fs.fill[std::size_t(n)] = T(std::clamp(phi, 0.0, 1.0));
  };

  // The interface cells, in row order (list_interface_cells, made at the start of the step).
  const auto& surface = fs.interface_cells;

  // 1. Mark interface cells.
  for_each_listed(surface, [&](index_t n) {
    bool gas = false, liquid = false;
    neighbours(n, [&](int, index_t nb) {
      gas = gas || (flags[nb] & kGas);
      liquid = liquid || (flags[nb] & kLiquid);
    });
    const double m = fs.mass[std::size_t(n)], rho = cell_density_double(f, n);
    conv[std::size_t(n)] = kKeep;
    if (m > (1 + kappa) * rho || !gas)
      conv[std::size_t(n)] = kInterfaceToFluid;
    else if (m < -kappa * rho || !liquid)
      conv[std::size_t(n)] = kInterfaceToGas;
  });
  auto& marked = fs.marked;
  detail::select_cells(surface, marked, [&](index_t n) { return conv[std::size_t(n)] != kKeep; });
  ConversionCounts counts;
  // The pool of isolated cells is shared by every interface cell of the whole box: on a rank's
  // box (parallel/) its sums are over the owned cells, then over the ranks, on every step.
  auto owned = [&](index_t n) {
    if (box.whole()) return true;
    const auto [x, y, z] = g.coords(n);
    return box.owns(g, x, y, z);
  };
  if (marked.empty()) {  // the common step: nothing converts, the fills follow the masses
    double pool_share = 0;
    if (global) {
      std::int64_t kept_interface = 0;
      for (index_t n : surface) kept_interface += owned(n);
      ExactSum sums[1];
      std::int64_t c[2] = {0, kept_interface};
      (*global)(sums, c);
      if (c[0] && c[1]) pool_share = sums[0].value() / double(c[1]);
    }
    if (pool_share != 0.0)
      for_each_listed(surface, [&](index_t n) {
        fs.mass[std::size_t(n)] += pool_share;
        update_fill(n);
      });
    else
      for_each_listed(surface, update_fill);
    return counts;
  }
  // The touched cells: the marked cells and their neighbours, each once, in a fixed order.
  auto& near = fs.touched_cells;
  near.clear();
  for (index_t n : marked) {
    if (!touched[std::size_t(n)]) touched[std::size_t(n)] = 1, near.push_back(n);
    neighbours(n, [&](int, index_t nb) {
      if (!touched[std::size_t(nb)]) touched[std::size_t(nb)] = 1, near.push_back(nb);
    });
  }
  std::sort(near.begin(), near.end());

  // 2a. Gas next to a filling cell becomes interface; an emptying cell next to a filling one stays.
  //     Written into the high bits so the pass reads only the marks of pass 1.
  constexpr std::uint8_t kNew = 0x10;
  for_each_listed(near, [&](index_t n) {
    const std::uint8_t fl = flags[n], c = conv[std::size_t(n)];
    if (!(fl & kGas) && c != kInterfaceToGas) return;
    bool filling = false;
    neighbours(n, [&](int, index_t nb) { filling = filling || (conv[std::size_t(nb)] & 0x0f) == kInterfaceToFluid; });
    if (filling) conv[std::size_t(n)] = std::uint8_t(kNew | ((fl & kGas) ? kGasToInterface : kKeep));
  });
  for_each_listed(near, [&](index_t n) {
    if (conv[std::size_t(n)] & kNew) conv[std::size_t(n)] &= 0x0f;
  });
  // 2b. Fluid next to an emptying cell becomes interface.
  for_each_listed(near, [&](index_t n) {
    if (!(flags[n] & kFluid)) return;
    bool emptying = false;
    neighbours(n, [&](int, index_t nb) { emptying = emptying || conv[std::size_t(nb)] == kInterfaceToGas; });
    if (emptying) conv[std::size_t(n)] = kFluidToInterface;
  });
  // 3. Refill: equilibrium of the neighbours' mean rho and u, plus their mean non-equilibrium part.
  for_each_listed(near, [&](index_t n) {
    if (conv[std::size_t(n)] != kGasToInterface) return;
    double rho_sum = 0, u_sum[3] = {0, 0, 0}, neq[L::Q] = {};
    int count = 0;
    neighbours(n, [&](int, index_t nb) {
      if (!(flags[nb] & kLiquid) || conv[std::size_t(nb)] == kInterfaceToGas) return;
      const Macro m = stored_macro(f, nb, (flags[nb] & kInterface) ? double(fs.fill[std::size_t(nb)]) : 1.0, accel);
      const double usq = m.ux * m.ux + m.uy * m.uy + m.uz * m.uz;
      for (int i = 0; i < L::Q; ++i)
        neq[i] += double(f(nb, i)) - equilibrium_shifted<double>(i, m.rho - 1.0, m.rho, m.ux, m.uy, m.uz, usq);
      rho_sum += m.rho, u_sum[0] += m.ux, u_sum[1] += m.uy, u_sum[2] += m.uz;
      ++count;
    });
    const double rho = rho_sum / count, ux = u_sum[0] / count, uy = u_sum[1] / count, uz = u_sum[2] / count;
    const double usq = ux * ux + uy * uy + uz * uz;
    for (int i = 0; i < L::Q; ++i)
      f(n, i) = T(equilibrium_shifted<double>(i, rho - 1.0, rho, ux, uy, uz, usq) + neq[i] / count);
  });
  // 4. Which cells are liquid after the step; a converting cell with no such neighbour has nowhere
  //    to put its excess and does not convert. Receivers are counted and gathered with this same
  //    predicate, evaluated once before anything changes, so every share lands exactly once.
  for_each_listed(near, [&](index_t n) {
    const std::uint8_t fl = flags[n], c = conv[std::size_t(n)];
    after[std::size_t(n)] =
        (fl & kFluid) || ((fl & kInterface) && c != kInterfaceToGas) || ((fl & kGas) && c == kGasToInterface);
  });
  for_each_listed(marked, [&](index_t n) {
    const std::uint8_t c = conv[std::size_t(n)];
    if (c != kInterfaceToFluid && c != kInterfaceToGas) return;  // undone in 2a
    int receivers = 0;
    neighbours(n, [&](int, index_t nb) { receivers += after[std::size_t(nb)]; });
    if (receivers == 0) {  // isolated: pooled below (an emptying cell), or kept (a filling one)
      conv[std::size_t(n)] = c == kInterfaceToGas ? kIsolatedToGas : kKeep;
      return;
    }
    const double m = fs.mass[std::size_t(n)];
    const double excess = c == kInterfaceToFluid ? m - cell_density_double(f, n) : m;
    fs.share[std::size_t(n)] = excess / receivers;
  });
  // The pool of isolated cells, and the interface cells that will share it (serial: thread-independent).
  ExactSum pool_sum[1];
  std::int64_t isolated_after[2] = {0, 0};  // isolated cells, interface cells after the step
  std::int64_t &isolated = isolated_after[0], &interface_after = isolated_after[1];
  for (index_t n : surface) {
    if (!owned(n)) continue;
    const std::uint8_t c = conv[std::size_t(n)];
    if (c == kIsolatedToGas) pool_sum[0].add(fs.mass[std::size_t(n)]), ++isolated;
    interface_after += c == kKeep;  // a kept interface cell (a filling one becomes fluid)
  }
  for (index_t n : near)
    interface_after +=
        owned(n) && (conv[std::size_t(n)] == kGasToInterface || conv[std::size_t(n)] == kFluidToInterface);
  const std::int64_t isolated_here = isolated;  // the owned ones (counts are of a rank's own cells)
  if (global) (*global)(pool_sum, isolated_after);
  double pool = pool_sum[0].value();
  if (isolated && interface_after == 0) {  // nobody to take it: the droplets stay
    for (index_t n : marked)
      if (conv[std::size_t(n)] == kIsolatedToGas) conv[std::size_t(n)] = kKeep;
    pool = 0, isolated = 0;
  }
  // 5. Apply the new states, then gather the shares into the masses (fluid cells: their rest
  //    population) and set the fills.
  std::int64_t kept = 0;
  const bool track = fs.changed_at.size() > 0;
  for (index_t n : near) {
    const std::uint8_t c = conv[std::size_t(n)];
    const int own = c == kKeep && !(flags[n] & kInterface) ? 0 : int(owned(n));  // counted (a rank's own cells)
    if (track && c != kKeep) {
      std::int32_t& last = fs.changed_at[std::size_t(n)];
      counts.flicker += own && fs.step - last <= kFlickerWindow;
      last = fs.step;
    }
    if (c == kInterfaceToFluid) flags[n] = kFluid, counts.to_fluid += own;
    if (c == kInterfaceToGas || c == kIsolatedToGas) flags[n] = kGas, counts.to_gas += own;
    if (c == kGasToInterface) flags[n] = kInterface, fs.mass[std::size_t(n)] = 0.0, counts.from_gas += own;
    if (c == kFluidToInterface) flags[n] = kInterface, counts.from_fluid += own;
    if (c == kKeep && (flags[n] & kInterface) && !after[std::size_t(n)]) kept += own;  // an undone emptying
  }
  counts.kept_for_mass = kept;
  counts.isolated = isolated ? isolated_here : 0;
  const double pool_share = isolated ? pool / double(interface_after) : 0.0;
  for_each_listed(near, [&](index_t n) {
    const std::uint8_t fl = flags[n], c = conv[std::size_t(n)];
    if (!(fl & kLiquid)) {
      fs.mass[std::size_t(n)] = 0.0, fs.fill[std::size_t(n)] = T(0);
      return;
    }
    double gained = 0;
    if (after[std::size_t(n)]) neighbours(n, [&](int, index_t nb) { gained += fs.share[std::size_t(nb)]; });
    if (fl & kFluid) {
      f(n, 0) += T(gained);
      fs.fill[std::size_t(n)] = T(1);
    } else {
      if (c == kFluidToInterface) fs.mass[std::size_t(n)] = cell_density_double(f, n);
      fs.mass[std::size_t(n)] += gained + pool_share;
      update_fill(n);
    }
  });
  // The interface cells away from every conversion: their share of the pool, and their fills.
  for_each_listed(surface, [&](index_t n) {
    if (touched[std::size_t(n)]) return;
    fs.mass[std::size_t(n)] += pool_share;
    update_fill(n);
  });
  // The marks are cleared, so that every cell outside the touched ones always reads as kept, not
  // receiving and sharing nothing.
  for_each_listed(near, [&](index_t n) {
    conv[std::size_t(n)] = kKeep, after[std::size_t(n)] = 0, fs.share[std::size_t(n)] = 0.0;
    touched[std::size_t(n)] = 0;
  });
  return counts;
}

}  // namespace lbm
