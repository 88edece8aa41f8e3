# The embedded default case is cases/default.toml itself (lbm_drum without a case runs exactly it).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/default.toml)
file(READ ${PROJECT_SOURCE_DIR}/cases/default.toml LBM_DEFAULT_CASE)
configure_file(case/default_case.hpp.in ${PROJECT_BINARY_DIR}/generated/lbm/case/default_case.hpp @ONLY)

add_library(lbm STATIC
  case/case.cpp
  scene/scene.cpp
  scene/drum_scene.cpp
  scene/incline_scene.cpp
  scene/column_scene.cpp
  scene/tank_scene.cpp
  run/runner.cpp
  run/free_surface_run_double.cpp
  run/free_surface_run_float.cpp
  run/checkpoint_files.cpp
  run/machine.cpp
  run/scene_geometry.cpp
  run/signals.cpp
  run/summary_json.cpp
  run/colour_gradient_run.cpp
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
