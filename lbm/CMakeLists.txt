add_library(lbm STATIC
  units/unit_converter.cpp
  verification/exact_solutions.cpp
  io/vti_writer.cpp
)
add_library(lbm::lbm ALIAS lbm)
target_include_directories(lbm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lbm PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen fmt::fmt PRIVATE VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
target_compile_definitions(lbm PUBLIC LBM_VERSION="${PROJECT_VERSION}" LBM_GIT_HASH="${LBM_GIT_HASH}")
