# Material-core tests: plain C++, no deal.II.
add_executable(material_tests
  test_calibration.cc
  test_admissibility.cc
  test_material_tangent.cc
  test_material_properties.cc
  test_material_stress.cc
  test_law_wu.cc)
target_link_libraries(material_tests PRIVATE cosserat_material_core GTest::gtest_main)
target_compile_options(material_tests PRIVATE -O2)
gtest_discover_tests(material_tests DISCOVERY_TIMEOUT 60)

# Driver and parameter tests (deal.II's ParameterHandler).
add_executable(point_tests test_element_test.cc test_parameters.cc)
target_link_libraries(point_tests cosserat_point GTest::gtest_main)
cosserat_setup_target(point_tests)
gtest_discover_tests(point_tests DISCOVERY_TIMEOUT 60)

# Finite-element tests on small meshes (one MPI rank).
find_package(GTest REQUIRED)
add_executable(fe_tests test_fe.cc)
target_link_libraries(fe_tests cosserat_fe cosserat_point GTest::gtest)
target_compile_definitions(fe_tests PRIVATE COSSERAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cosserat_setup_target(fe_tests)
gtest_discover_tests(fe_tests DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# Path following and step control on an analytic snap-back (no mesh).
add_executable(path_following_tests test_path_following.cc)
target_link_libraries(path_following_tests cosserat_fe GTest::gtest_main)
cosserat_setup_target(path_following_tests)
gtest_discover_tests(path_following_tests DISCOVERY_TIMEOUT 60)

# Periodic shear, simple shear under a rigid plate, the void-ratio field.
add_executable(problem_tests test_problems.cc)
target_link_libraries(problem_tests cosserat_fe GTest::gtest)
cosserat_setup_target(problem_tests)
gtest_discover_tests(problem_tests DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
