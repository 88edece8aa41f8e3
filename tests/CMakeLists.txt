include(GoogleTest)

# lbm_test(NAME LABEL sources...): one GoogleTest executable, its tests discovered into CTest with LABEL.
# The sanitizer build runs only the quick tests (make sanitize), so it builds only those.
function(lbm_test name label)
  if(LBM_SANITIZE AND NOT label STREQUAL "quick")
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lbm::lbm GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # One OpenMP thread per test: ctest runs them side by side (-j), and oversubscribed OpenMP
  # barriers would spin against each other.
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" ENVIRONMENT "OMP_NUM_THREADS=1" DISCOVERY_TIMEOUT 60)
endfunction()

lbm_test(test_lattice quick unit/lattice_test.cpp)
lbm_test(test_units quick unit/units_test.cpp)
lbm_test(test_rheology quick unit/rheology_test.cpp)
lbm_test(test_boundary quick unit/boundary_test.cpp)
lbm_test(test_kernel quick unit/kernel_test.cpp)
lbm_test(test_fast_kernel quick unit/fast_kernel_test.cpp)
lbm_test(test_case quick unit/case_test.cpp)

lbm_test(test_poiseuille quick verification/poiseuille_test.cpp)
lbm_test(test_shear_wave quick verification/shear_wave_test.cpp)
lbm_test(test_sound_wave quick verification/sound_wave_test.cpp)
lbm_test(test_bingham quick verification/bingham_test.cpp)
lbm_test(test_mu_i_couette quick verification/mu_i_couette_test.cpp)
lbm_test(test_two_layer quick verification/two_layer_test.cpp)
lbm_test(test_circular_couette verification verification/circular_couette_test.cpp)
lbm_test(test_spin_up verification verification/spin_up_test.cpp)
lbm_test(test_solid_body verification verification/solid_body_test.cpp)
lbm_test(test_io quick unit/io_test.cpp)
target_link_libraries(test_io PRIVATE VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
lbm_test(test_resting_pool quick verification/resting_pool_test.cpp)
lbm_test(test_active_cells quick verification/active_cells_test.cpp)
lbm_test(test_free_surface verification verification/free_surface_test.cpp)
lbm_test(test_bagnold verification verification/bagnold_test.cpp)
lbm_test(test_dam_break verification verification/dam_break_test.cpp)
lbm_test(test_colour_gradient verification verification/colour_gradient_test.cpp)
lbm_test(test_scenes verification scenes/scene_test.cpp)
if(TARGET test_scenes)
  target_compile_definitions(test_scenes PRIVATE LBM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_scenes PRIVATE VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
endif()
lbm_test(test_restart verification scenes/restart_test.cpp)
lbm_test(test_drum_regimes drum scenes/drum_regime_test.cpp)
if(TARGET test_drum_regimes)
  target_compile_definitions(test_drum_regimes PRIVATE LBM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Post-processing (postprocess/, on Debian's /usr/bin/python3): drum_metrics.py on synthetic fields
# (lbm_drum output and OpenFOAM cases), against the solver's own figures, and the interFoam case
# writer end to end (needs Debian's openfoam, which make test installs). Not in the sanitizer build.
if(NOT LBM_SANITIZE)
  foreach(py drum_metrics fv_case lbm_agreement reports bench memory)
    add_test(NAME Python.${py} COMMAND /usr/bin/python3 -m unittest -v test_${py}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${py} PROPERTIES LABELS "python"
      ENVIRONMENT "LBM_DRUM=$<TARGET_FILE:lbm_drum>;LBM_BENCH=$<TARGET_FILE:lbm_bench>;OMP_NUM_THREADS=1;WM_PROJECT_DIR=/usr/share/openfoam;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The stability suite (tests/stability, docs/stability.md): every case of cases/stability in double
# and float, each run and checked against cases/stability/expectations.toml. `ctest -L stability`
# runs it alone; `make stability` also writes the table of docs/stability.md.
if(NOT LBM_SANITIZE)
  execute_process(COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stability/stability_suite.py list
                  OUTPUT_VARIABLE LBM_STABILITY_CASES OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tests/stability/stability_suite.py list failed (needs /usr/bin/python3 >= 3.11)")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/stability/expectations.toml)
  string(REPLACE "\n" ";" LBM_STABILITY_CASES "${LBM_STABILITY_CASES}")
  foreach(case ${LBM_STABILITY_CASES})
    foreach(precision double float)
      add_test(NAME Stability.${case}.${precision}
               COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stability/stability_suite.py run ${case} ${precision}
                       --work ${CMAKE_BINARY_DIR}/stability)
      # The long run first (COST), so that -j2 does not leave it alone at the end.
      if(case STREQUAL "long_run")
        set(cost 100)
      else()
        set(cost 1)
      endif()
      set_tests_properties(Stability.${case}.${precision} PROPERTIES LABELS "stability" TIMEOUT 600 COST ${cost}
        ENVIRONMENT "LBM_DRUM=$<TARGET_FILE:lbm_drum>;OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
    endforeach()
  endforeach()
  # The ensemble tool (tests/stability/ensemble.py, docs/stability.md finding 8) on one robust case:
  # its six perturbed runs must all end, in the cascading regime.
  add_test(NAME Stability.ensemble_tool
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stability/ensemble.py tool_check --cases tau_min_0.501
                   --jobs 1 --work ${CMAKE_BINARY_DIR}/stability/ensemble)
  set_tests_properties(Stability.ensemble_tool PROPERTIES LABELS "stability" TIMEOUT 600
    PASS_REGULAR_EXPRESSION "in all: 6 runs, 0 blew up \\(caught\\), 6 ended in the expected regime"
    ENVIRONMENT "LBM_DRUM=$<TARGET_FILE:lbm_drum>;OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
endif()

# The bad-input corpus (tests/bad_cases/, docs/reliability.md): every entry of expected.toml runs
# lbm_drum and checks the exit status, the message and that nothing was written.
if(NOT LBM_SANITIZE)
  execute_process(COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reliability/bad_cases.py list
                  OUTPUT_VARIABLE LBM_BAD_CASES OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tests/reliability/bad_cases.py list failed (needs /usr/bin/python3 >= 3.11)")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad_cases/expected.toml)
  string(REPLACE "\n" ";" LBM_BAD_CASES "${LBM_BAD_CASES}")
  foreach(name ${LBM_BAD_CASES})
    add_test(NAME BadCase.${name} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reliability/bad_cases.py run ${name})
    set_tests_properties(BadCase.${name} PROPERTIES LABELS "reliability" TIMEOUT 120
      ENVIRONMENT "LBM_DRUM=$<TARGET_FILE:lbm_drum>;OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
# A full disk and a read-only output directory (tests/reliability/disk_full.py): a small tmpfs,
# mounted as root or in a user namespace; skipped (77) where neither is allowed.
if(NOT LBM_SANITIZE)
  foreach(what full readonly)
    add_test(NAME Reliability.disk_${what} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reliability/disk_full.py ${what})
    set_tests_properties(Reliability.disk_${what} PROPERTIES LABELS "reliability" TIMEOUT 300 SKIP_RETURN_CODE 77
      ENVIRONMENT "LBM_DRUM=$<TARGET_FILE:lbm_drum>;OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
# lbm_drum as a process (tests/reliability/interrupt.py): SIGINT and SIGTERM between two outputs,
# restarted bit for bit, in both precisions; edited checkpoints refused.
if(NOT LBM_SANITIZE)
  foreach(sig SIGINT SIGTERM)
    foreach(precision double float)
      add_test(NAME Reliability.${sig}.${precision}
               COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reliability/interrupt.py signal ${sig} ${precision})
      set_tests_properties(Reliability.${sig}.${precision} PROPERTIES LABELS "reliability" TIMEOUT 300
        ENVIRONMENT "LBM_DRUM=$<TARGET_FILE:lbm_drum>;OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
    endforeach()
  endforeach()
  add_test(NAME Reliability.incompatible_checkpoint
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reliability/interrupt.py incompatible)
  set_tests_properties(Reliability.incompatible_checkpoint PROPERTIES LABELS "reliability" TIMEOUT 300
    ENVIRONMENT "LBM_DRUM=$<TARGET_FILE:lbm_drum>;OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
endif()
