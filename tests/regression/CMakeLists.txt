add_test(NAME cosserat_point_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_point_cli.sh
          $<TARGET_FILE:cosserat-point> ${PROJECT_SOURCE_DIR})
add_test(NAME cosserat_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_cli.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR})
add_test(NAME cosserat_mpi_1_vs_2_ranks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_mpi.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR})
set_tests_properties(cosserat_mpi_1_vs_2_ranks PROPERTIES PROCESSORS 2)
add_test(NAME cosserat_path_following_snap_back
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_path_following.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR})
set_tests_properties(cosserat_path_following_snap_back PROPERTIES PROCESSORS 2)
add_test(NAME cosserat_repeatable_on_2_ranks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_repeatable.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR})
set_tests_properties(cosserat_repeatable_on_2_ranks PROPERTIES PROCESSORS 2)
add_test(NAME cosserat_problems
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_problems.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR})
set_tests_properties(cosserat_problems PROPERTIES PROCESSORS 2
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
# Shear-band analysis (scripts/band_analysis.py, band_sweep.py) on synthetic
# fields and profiles; needs /usr/bin/python3 with numpy and matplotlib only.
add_test(NAME band_analysis_synthetic
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/band_analysis_synthetic.py ${PROJECT_SOURCE_DIR})
set_tests_properties(band_analysis_synthetic PROPERTIES TIMEOUT 900)
add_test(NAME cosserat_refinement
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_refinement.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR})
set_tests_properties(cosserat_refinement PROPERTIES PROCESSORS 2 TIMEOUT 900
  LABELS "regression;mpi")
add_test(NAME cosserat_restart
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_restart.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR})
set_tests_properties(cosserat_restart PROPERTIES PROCESSORS 2 TIMEOUT 900)
if(TARGET cosserat-dem)
  set(dem_exe $<TARGET_FILE:cosserat-dem>)
else()
  set(dem_exe "")
endif()
add_test(NAME cosserat_reliability
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_reliability.sh
          $<TARGET_FILE:cosserat> $<TARGET_FILE:cosserat-point> ${PROJECT_SOURCE_DIR} ${dem_exe})
set_tests_properties(cosserat_reliability PROPERTIES TIMEOUT 600)

# Faults that must not pass silently (issue: checked checkpoints, full disks,
# one run per directory, void ratios in range) and every shipped FE input on
# 1 and 2 ranks under a time limit.
add_test(NAME cosserat_faults
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_faults.sh
          $<TARGET_FILE:cosserat> $<TARGET_FILE:cosserat-point> ${PROJECT_SOURCE_DIR} ${dem_exe})
set_tests_properties(cosserat_faults PROPERTIES TIMEOUT 600)
add_test(NAME cosserat_shipped_inputs_on_1_and_2_ranks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_shipped_inputs.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR} 240)
set_tests_properties(cosserat_shipped_inputs_on_1_and_2_ranks PROPERTIES PROCESSORS 2
  TIMEOUT 1200)

# ParaView (pvbatch) reads the FE and DEM outputs; skipped (77) without it.
add_test(NAME paraview_reads_the_outputs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paraview_outputs.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR} ${dem_exe})
set_tests_properties(paraview_reads_the_outputs PROPERTIES PROCESSORS 2 TIMEOUT 600
  SKIP_RETURN_CODE 77)

set_property(TEST cosserat_point_cli cosserat_cli cosserat_mpi_1_vs_2_ranks cosserat_path_following_snap_back cosserat_repeatable_on_2_ranks cosserat_problems band_analysis_synthetic cosserat_restart cosserat_reliability cosserat_faults cosserat_shipped_inputs_on_1_and_2_ranks
  paraview_reads_the_outputs APPEND PROPERTY LABELS regression)
set_property(TEST cosserat_mpi_1_vs_2_ranks cosserat_path_following_snap_back cosserat_repeatable_on_2_ranks cosserat_problems
  cosserat_restart cosserat_shipped_inputs_on_1_and_2_ranks paraview_reads_the_outputs
  APPEND PROPERTY LABELS mpi)

# Reference tests: an input and the outputs it must reproduce, compared by
# numdiff (tests/regression/reference/NAME.test; run_reference_test.sh
# explains the format and rewrites the references with --update).
file(GLOB _reference_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reference/*.test)
foreach(_test ${_reference_tests})
  get_filename_component(_name ${_test} NAME_WE)
  file(STRINGS ${_test} _mpi REGEX "^MPI: *[0-9]+")
  string(REGEX REPLACE "^MPI: *" "" _ranks "${_mpi}")
  add_test(NAME reference.${_name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_reference_test.sh
            $<TARGET_FILE:cosserat> ${_test} ${PROJECT_SOURCE_DIR})
  set_tests_properties(reference.${_name} PROPERTIES PROCESSORS ${_ranks} TIMEOUT 600
    LABELS regression
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  if(_ranks GREATER 1)
    set_property(TEST reference.${_name} APPEND PROPERTY LABELS mpi)
  endif()
endforeach()
