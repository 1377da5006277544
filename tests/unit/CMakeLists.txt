# Unit tests, labelled for `ctest -L`: unit (no mesh), fe (small meshes, one
# rank); the DEM tests (dem/) are labelled dem, the regression tests
# regression and, when they use two ranks, mpi.

# Material core: plain C++, no deal.II. A law's own tests are
# test_law_<name>.cc and are picked up without editing this file.
file(GLOB _law_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_law_*.cc)
add_executable(material_tests
  test_calibration.cc
  test_admissibility.cc
  test_material_tangent.cc
  test_material_properties.cc
  test_material_stress.cc
  ${_law_tests})
target_link_libraries(material_tests PRIVATE cosserat_testing GTest::gtest_main)
cosserat_setup_plain_target(material_tests)
gtest_discover_tests(material_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Every registered law through the same checks (needs the registry).
add_executable(law_tests test_registered_laws.cc)
target_link_libraries(law_tests cosserat_material cosserat_testing GTest::gtest_main)
cosserat_setup_target(law_tests)
gtest_discover_tests(law_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Driver and parameter tests (deal.II's ParameterHandler).
add_executable(point_tests test_strain_path_driver.cc test_parameters.cc)
target_link_libraries(point_tests cosserat_point GTest::gtest_main)
cosserat_setup_target(point_tests)
gtest_discover_tests(point_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# escaped, so that the list reaches ENVIRONMENT whole through gtest_discover_tests
set(_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1\\;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# Finite-element tests on small meshes (one MPI rank).
add_executable(fe_tests test_fe.cc)
target_link_libraries(fe_tests cosserat_fe_application cosserat_point GTest::gtest)
target_compile_definitions(fe_tests PRIVATE COSSERAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cosserat_setup_target(fe_tests)
gtest_discover_tests(fe_tests DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "${_mpi_env}" LABELS fe)

# Path following and step control on an analytic snap-back (no mesh).
add_executable(path_following_tests test_path_following.cc)
target_link_libraries(path_following_tests cosserat_solver GTest::gtest_main)
cosserat_setup_target(path_following_tests)
gtest_discover_tests(path_following_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Periodic shear, simple shear under a rigid plate, the void-ratio field.
add_executable(problem_tests test_problems.cc)
target_link_libraries(problem_tests cosserat_fe_application GTest::gtest)
cosserat_setup_target(problem_tests)
gtest_discover_tests(problem_tests DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "${_mpi_env}" LABELS fe)

# The per-step postprocessors on synthetic fields (one rank).
add_executable(postprocess_tests test_postprocess.cc)
target_link_libraries(postprocess_tests cosserat_postprocess GTest::gtest)
cosserat_setup_target(postprocess_tests)
gtest_discover_tests(postprocess_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "${_mpi_env}" LABELS fe)
