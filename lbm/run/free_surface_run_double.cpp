/// \brief The free-surface run (run/free_surface_run.hpp) with double populations.
#include "lbm/run/free_surface_run_impl.hpp"

namespace lbm {

template int run_free_surface<double>(const Case&, const Scene&, const RunOptions&);

}  // namespace lbm
