# Unit tests, labelled for `ctest -L`: unit (no mesh), fe (small meshes, one
# rank), and material for the tests of the material core, the law registry
# and the material-point driver, which need no finite-element library (the
# sanitizer job runs them: scripts/sanitizer_tests.sh); the DEM tests (dem/)
# are labelled dem, the regression tests regression and, when they use two
# ranks, mpi.
include(${PROJECT_SOURCE_DIR}/cmake/cosserat_tests.cmake)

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
cosserat_discover_tests(material_tests LABELS unit material)

# Every registered law through the same checks (needs the registry).
add_executable(law_tests test_registered_laws.cc)
target_link_libraries(law_tests cosserat_material cosserat_testing GTest::gtest_main)
cosserat_setup_target(law_tests)
cosserat_discover_tests(law_tests LABELS unit material)

# Driver and parameter tests (deal.II's ParameterHandler).
add_executable(point_tests test_strain_path_driver.cc test_parameters.cc)
target_link_libraries(point_tests cosserat_point GTest::gtest_main)
cosserat_setup_target(point_tests)
cosserat_discover_tests(point_tests LABELS unit material)

set(_mpi_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)

# Finite-element tests on small meshes (one MPI rank).
add_executable(fe_tests test_fe.cc)
target_link_libraries(fe_tests cosserat_fe_application cosserat_point GTest::gtest)
target_compile_definitions(fe_tests PRIVATE COSSERAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cosserat_setup_target(fe_tests)
cosserat_discover_tests(fe_tests LABELS fe ENVIRONMENT ${_mpi_env})

# Path following and step control on an analytic snap-back (no mesh).
add_executable(path_following_tests test_path_following.cc)
target_link_libraries(path_following_tests cosserat_solver GTest::gtest_main)
cosserat_setup_target(path_following_tests)
cosserat_discover_tests(path_following_tests LABELS unit)

# Periodic shear, simple shear under a rigid plate, the void-ratio field.
add_executable(problem_tests test_problems.cc)
target_link_libraries(problem_tests cosserat_fe_application GTest::gtest)
cosserat_setup_target(problem_tests)
cosserat_discover_tests(problem_tests LABELS fe ENVIRONMENT ${_mpi_env})

# The data readers of common/ (CSV, VTU) on files of deal.II and ParaView,
# checked file writing and manifests (no mesh, no MPI).
add_executable(data_reader_tests test_data_readers.cc)
target_link_libraries(data_reader_tests cosserat_common GTest::gtest_main)
target_compile_definitions(data_reader_tests PRIVATE
  COSSERAT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
cosserat_setup_target(data_reader_tests)
cosserat_discover_tests(data_reader_tests LABELS unit)

# The per-step postprocessors on synthetic fields (one rank).
add_executable(postprocess_tests test_postprocess.cc)
target_link_libraries(postprocess_tests cosserat_postprocess GTest::gtest)
cosserat_setup_target(postprocess_tests)
cosserat_discover_tests(postprocess_tests LABELS fe ENVIRONMENT ${_mpi_env})
