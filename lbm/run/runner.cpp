#include "lbm/run/runner.hpp"

#include <string>

#include "lbm/core/error.hpp"
#include "lbm/parallel/communicator.hpp"
#include "lbm/parallel/decomposition.hpp"
#include "lbm/parallel/distributed.hpp"
#include "lbm/run/colour_gradient_run.hpp"
#include "lbm/run/free_surface_run.hpp"
#include "lbm/run/signals.hpp"

namespace lbm {

int run_scene(const Case& c, const Scene& sc, const RunOptions& o) {
  // SIGINT / SIGTERM finish the current step, write a checkpoint and the summary, exit 130.
  run::install_signal_handlers();
  const parallel::Communicator& world = parallel::Session::world();
  if (world.parallel()) {
    // Every rank refuses alike, before anything is written or sent.
    const int halo = sc.colour_gradient() ? parallel::kColourGradientHalo : parallel::kFreeSurfaceHalo;
    try {
      (void)parallel::choose_dims(sc.setup.grid, world.size(), halo);
    } catch (const Error& e) {
      throw CaseError(std::string(e.what()) + "; the " +
                      (sc.colour_gradient() ? "colour-gradient model" : "free surface") + " needs " +
                      std::to_string(halo) + " halo layers on every cut side (docs/scaling.md)");
    }
  }
  if (sc.colour_gradient()) return run_colour_gradient(c, sc, o);
  return sc.single_precision ? run_free_surface<float>(c, sc, o) : run_free_surface<double>(c, sc, o);
}

}  // namespace lbm
