include(GoogleTest)

# lbm_test(NAME LABEL sources...): one GoogleTest executable, its tests discovered into CTest with LABEL.
function(lbm_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lbm::lbm GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60)
endfunction()

lbm_test(test_lattice quick unit/lattice_test.cpp)
lbm_test(test_units quick unit/units_test.cpp)
lbm_test(test_rheology quick unit/rheology_test.cpp)
lbm_test(test_boundary quick unit/boundary_test.cpp)
lbm_test(test_kernel quick unit/kernel_test.cpp)

lbm_test(test_poiseuille quick verification/poiseuille_test.cpp)
lbm_test(test_shear_wave quick verification/shear_wave_test.cpp)
lbm_test(test_bingham quick verification/bingham_test.cpp)
lbm_test(test_mu_i_couette quick verification/mu_i_couette_test.cpp)
lbm_test(test_two_layer quick verification/two_layer_test.cpp)
lbm_test(test_circular_couette verification verification/circular_couette_test.cpp)
lbm_test(test_spin_up verification verification/spin_up_test.cpp)
lbm_test(test_solid_body verification verification/solid_body_test.cpp)
