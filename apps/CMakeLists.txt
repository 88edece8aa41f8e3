add_executable(lbm_drum lbm_drum.cpp)
target_link_libraries(lbm_drum PRIVATE lbm::run CLI11::CLI11 fmt::fmt)

add_executable(lbm_bench lbm_bench.cpp)
target_link_libraries(lbm_bench PRIVATE lbm::run CLI11::CLI11 fmt::fmt)
