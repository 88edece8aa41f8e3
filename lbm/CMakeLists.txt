# The embedded default case is cases/default.toml itself (lbm_drum without a case runs exactly it).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/default.toml)
file(READ ${PROJECT_SOURCE_DIR}/cases/default.toml LBM_DEFAULT_CASE)
configure_file(case/default_case.hpp.in ${PROJECT_BINARY_DIR}/generated/lbm/case/default_case.hpp @ONLY)

# lbm: the solver, its models and the case, scene, units and I/O layers. lbm_run: the runs of
# lbm_drum (run/), the largest translation units; only the apps and the tests of whole runs link it,
# so the other tests build beside it, and the sanitizer build (quick tests only) leaves it out.
add_library(lbm STATIC
  case/case.cpp
  scene/scene.cpp
  scene/drum_scene.cpp
  scene/incline_scene.cpp
  scene/column_scene.cpp
  scene/tank_scene.cpp
  units/discretisation.cpp
  verification/exact_solutions.cpp
  io/vti_writer.cpp
  io/checkpoint.cpp
  io/atomic_file.cpp
  parallel/communicator.cpp
)
add_library(lbm::lbm ALIAS lbm)
target_include_directories(lbm PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(lbm PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus PRIVATE VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
target_include_directories(lbm PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(lbm PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_compile_definitions(lbm PUBLIC LBM_VERSION="${PROJECT_VERSION}" LBM_GIT_HASH="${LBM_GIT_HASH}")
if(MPI_CXX_FOUND)
  target_link_libraries(lbm PUBLIC MPI::MPI_CXX)
  target_compile_definitions(lbm PUBLIC LBM_HAVE_MPI=1)
endif()

if(NOT LBM_SANITIZE)
  add_library(lbm_run STATIC
    run/runner.cpp
    run/free_surface_run_double.cpp
    run/free_surface_run_float.cpp
    run/checkpoint_files.cpp
    run/machine.cpp
    run/scene_geometry.cpp
    run/signals.cpp
    run/summary_json.cpp
    run/colour_gradient_run.cpp
  )
  add_library(lbm::run ALIAS lbm_run)
  target_link_libraries(lbm_run PUBLIC lbm::lbm)
endif()
