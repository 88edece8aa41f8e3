/// \brief The run of a drum case with ambient.model = "colour_gradient": the grains and the
/// ambient fluid both resolved (solver/colour_gradient_solver.hpp). The same output directory as
/// the free-surface run (run/free_surface_run_impl.hpp): case.resolved.toml, run_info.toml, walls.vtp,
/// vtk/*.vti + drum.pvd, timeseries.csv (each phase's mass), checkpoint/*.h5, summary.json; the same
/// exit statuses (0, 3 unstable, 4 an output that cannot be written, 130 interrupted).
#pragma once

#include "lbm/case/case.hpp"
#include "lbm/run/runner.hpp"
#include "lbm/scene/scene.hpp"

namespace lbm {

/// Runs a colour-gradient drum scene (Scene::colour_gradient) built from `c`.
int run_colour_gradient(const Case& c, const Scene& scene, const RunOptions& options);

}  // namespace lbm
