/// \brief The run of a free-surface scene (ambient.model = "free_surface", run/free_surface_run_impl.hpp):
/// the drum, the incline, the column collapse, the dam break and the tank, with air as void. Each
/// precision is compiled in a file of its own (run/free_surface_run_double.cpp, _float.cpp), so
/// that a build on several cores compiles them side by side.
#pragma once

#include "lbm/case/case.hpp"
#include "lbm/core/types.hpp"
#include "lbm/run/runner.hpp"
#include "lbm/scene/scene.hpp"

namespace lbm {

/// Runs a free-surface scene built from `c` with populations of type T; the rheology is the
/// scene's (Scene::law). The exit statuses of run_scene.
template <Real T>
int run_free_surface(const Case& c, const Scene& scene, const RunOptions& options);

extern template int run_free_surface<double>(const Case&, const Scene&, const RunOptions&);
extern template int run_free_surface<float>(const Case&, const Scene&, const RunOptions&);

}  // namespace lbm
