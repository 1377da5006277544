# The Abaqus interface: the UMAT host with the Fortran UMATs of this folder
# (elasticity, von Mises plasticity, a PNEWDT cut, a NaN, an ABI probe), the
# exported umat_ and uel_ of libcosserat_abaqus.so against the native laws
# and element, and both programs on these (labels unit, fe, regression,
# mpi). The Fortran tests need gfortran (scripts/install_dependencies.sh).
include(CheckLanguage)
check_language(Fortran)
if(NOT CMAKE_Fortran_COMPILER)
  message(WARNING "No Fortran compiler: the tests of the Abaqus UMAT host are not "
                  "built (install gfortran, see scripts/install_dependencies.sh)")
  return()
endif()
enable_language(Fortran)

# compiled as a user would compile a UMAT for the host (docs/abaqus.md)
add_library(cosserat_test_umats SHARED umat_tests.f)
target_include_directories(cosserat_test_umats PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# fixed form: code past column 72 is cut silently otherwise
target_compile_options(cosserat_test_umats PRIVATE -Werror=line-truncation)

set(_abaqus_definitions
  COSSERAT_TEST_UMATS="$<TARGET_FILE:cosserat_test_umats>"
  COSSERAT_ABAQUS_LIBRARY="$<TARGET_FILE:cosserat_abaqus>")

add_executable(umat_host_tests test_umat_host.cc)
target_link_libraries(umat_host_tests cosserat_point cosserat_testing GTest::gtest_main
  ${CMAKE_DL_LIBS})
target_compile_definitions(umat_host_tests PRIVATE ${_abaqus_definitions})
add_dependencies(umat_host_tests cosserat_test_umats cosserat_abaqus)
cosserat_setup_target(umat_host_tests)
cosserat_discover_tests(umat_host_tests LABELS unit material)

# The exported uel_ and the UEL host against the native cell kernel.
add_executable(uel_tests test_uel.cc)
target_link_libraries(uel_tests cosserat_element cosserat_testing GTest::gtest_main
  ${CMAKE_DL_LIBS})
target_compile_definitions(uel_tests PRIVATE ${_abaqus_definitions})
add_dependencies(uel_tests cosserat_abaqus)
cosserat_setup_target(uel_tests)
gtest_discover_tests(uel_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fe)

# Both programs through the host (regression; the FE test uses 2 ranks).
add_test(NAME abaqus_point_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/abaqus_point_cli.sh
          $<TARGET_FILE:cosserat-point> ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:cosserat_test_umats>)
add_test(NAME abaqus_fe
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/abaqus_fe.sh
          $<TARGET_FILE:cosserat> ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:cosserat_test_umats>)
set_tests_properties(abaqus_point_cli PROPERTIES LABELS regression)
set_tests_properties(abaqus_fe PROPERTIES LABELS "regression;mpi" PROCESSORS 2 TIMEOUT 600)
