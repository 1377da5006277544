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
add_library(cosserat_test_umats SHARED umat_elastic.f umat_von_mises.f umat_abi.f)
target_include_directories(cosserat_test_umats PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

set(_abaqus_definitions
  COSSERAT_TEST_UMATS="$<TARGET_FILE:cosserat_test_umats>"
  COSSERAT_ABAQUS_LIBRARY="$<TARGET_FILE:cosserat_abaqus>")

add_executable(umat_host_tests test_umat_host.cc)
target_link_libraries(umat_host_tests cosserat_point cosserat_testing GTest::gtest_main
  ${CMAKE_DL_LIBS})
target_compile_definitions(umat_host_tests PRIVATE ${_abaqus_definitions})
add_dependencies(umat_host_tests cosserat_test_umats cosserat_abaqus)
cosserat_setup_target(umat_host_tests)
gtest_discover_tests(umat_host_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
