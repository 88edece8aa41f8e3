cmake_minimum_required(VERSION 3.22)
project(lbm_drum VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LBM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LBM_NATIVE "Tune for the build machine (-march=native)" ON)
option(LBM_BUILD_TESTS "Build the test suite" ON)
option(LBM_MPI "Build with MPI (parallel/) if CMake finds it; without it lbm_drum runs on one rank" ON)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(VTK 9 REQUIRED COMPONENTS IOXML CommonCore CommonDataModel)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
if(LBM_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

add_compile_options(-Wall -Wextra)
# std::sqrt must not set errno, or the rheology kernels do not vectorise (docs/performance.md).
add_compile_options(-fno-math-errno)
if(LBM_NATIVE AND NOT LBM_SANITIZE)
  add_compile_options(-march=native)
endif()
if(LBM_SANITIZE)
  # AddressSanitizer's instrumentation of the kernels forced inline (LBM_INLINE, core/types.hpp)
  # into whole unrolled cell loops took over ten minutes per test source; left to the compiler's
  # own inlining, 80 s. -O1 keeps ASan's usual set-up.
  add_compile_definitions(LBM_NO_FORCED_INLINE)
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE LBM_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT LBM_GIT_HASH)
  set(LBM_GIT_HASH "unknown")
endif()

add_subdirectory(lbm)
# The sanitizer build runs the quick tests alone: no apps, no runs (lbm/CMakeLists.txt).
if(NOT LBM_SANITIZE)
  add_subdirectory(apps)
endif()

if(LBM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
