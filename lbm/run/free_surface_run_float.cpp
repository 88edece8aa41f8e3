/// \brief The free-surface run (run/free_surface_run.hpp) with float populations.
#include "lbm/run/free_surface_run_impl.hpp"

namespace lbm {

template int run_free_surface<float>(const Case&, const Scene&, const RunOptions&);

}  // namespace lbm
