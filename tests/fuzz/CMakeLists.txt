# The case parser's fuzz target (make fuzz): its own small project, built with clang and
# libFuzzer + AddressSanitizer + UBSan, from lbm/case/ alone (no solver, VTK or HDF5).
cmake_minimum_required(VERSION 3.22)
project(lbm_case_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (libFuzzer): cmake -DCMAKE_CXX_COMPILER=clang++")
endif()
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)

set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
file(READ ${ROOT}/cases/default.toml LBM_DEFAULT_CASE)
configure_file(${ROOT}/lbm/case/default_case.hpp.in ${CMAKE_BINARY_DIR}/generated/lbm/case/default_case.hpp @ONLY)

add_executable(case_fuzz case_fuzz.cpp ${ROOT}/lbm/case/case.cpp)
target_include_directories(case_fuzz PRIVATE ${ROOT} ${CMAKE_BINARY_DIR}/generated)
target_compile_options(case_fuzz PRIVATE -g -O1 -Wall -Wextra -fsanitize=fuzzer,address,undefined
                                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_options(case_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(case_fuzz PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
