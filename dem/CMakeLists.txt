# Discrete-element module: the engine library (no FE dependency), the
# parameter/output layer, the calibration link and the cosserat-dem program.
cmake_minimum_required(VERSION 3.13)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  # Stand-alone configuration of the module (the project's root includes it otherwise).
  find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
  deal_ii_initialize_cached_variables()
  project(cosserat_dem LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  enable_testing()
  option(COSSERAT_BUILD_TESTS "Build the tests" ON)
  option(COSSERAT_BUILD_BENCHMARKS "Build the benchmarks" ON)
  set(COSSERAT_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
else()
  set(COSSERAT_ROOT ${PROJECT_SOURCE_DIR})
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CGAL REQUIRED)

add_library(cosserat_dem_engine STATIC
  engine/simulation.cc
  engine/contact_model.cc
  engine/generation.cc
  engine/particle_io.cc
  engine/averaging.cc
  engine/experiments.cc
  engine/fixes.cc
  engine/computes.cc
  engine/lammps_io.cc
  engine/field_maps.cc
  engine/contact_batch_lanes2.cc)
# The contact batches on 4 lanes (AVX2) are compiled for AVX2 and chosen at
# run time where the processor has it (contact_batch_lanes2.cc). No fused
# multiply-adds anywhere in the engine: the batches and the scalar kernel
# must round alike (and results should not depend on -march).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  target_sources(cosserat_dem_engine PRIVATE engine/contact_batch_lanes4.cc
    engine/kick_drift_lanes4.cc)
  set_source_files_properties(engine/contact_batch_lanes4.cc engine/kick_drift_lanes4.cc
    PROPERTIES COMPILE_OPTIONS "-mavx2")
  target_compile_definitions(cosserat_dem_engine PRIVATE COSSERAT_DEM_HAVE_LANES4=1)
endif()
target_compile_options(cosserat_dem_engine PRIVATE -ffp-contract=off)
target_include_directories(cosserat_dem_engine PUBLIC ${COSSERAT_ROOT})
find_package(ZLIB REQUIRED)
target_link_libraries(cosserat_dem_engine PUBLIC OpenMP::OpenMP_CXX ZLIB::ZLIB PRIVATE CGAL::CGAL)
# The engine is not a deal.II target (no deal_ii_setup_target), and deal.II
# empties CMAKE_CXX_FLAGS_RELEASE, so without flags of its own it would be
# compiled without optimisation (-O0: 16 times slower in dem_benchmark).
set(COSSERAT_DEM_ENGINE_FLAGS "-O3" CACHE STRING
    "Optimisation flags of the DEM engine and dem_benchmark in Release builds")
separate_arguments(cosserat_dem_engine_flags UNIX_COMMAND "${COSSERAT_DEM_ENGINE_FLAGS}")
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(cosserat_dem_engine PRIVATE ${cosserat_dem_engine_flags})
endif()

# Parameter files (deal.II ParameterHandler) and the programme's run logic.
add_library(cosserat_dem_app STATIC
  app/dem_parameters.cc
  app/run.cc
  app/run_log.cc
  app/test_output.cc
  app/checkpoint.cc
  app/free_motion.cc
  app/element_test.cc
  app/calibration_link.cc
  app/calibrate_command.cc
  app/lammps_export.cc
  app/lammps_command.cc)
target_link_libraries(cosserat_dem_app cosserat_dem_engine)
if(NOT TARGET cosserat_common)
  # Stand-alone: the shared input and output layer (common/) and --version.
  include(${COSSERAT_ROOT}/cmake/cosserat_target.cmake)
  if(NOT TARGET cosserat_version)
    include(${COSSERAT_ROOT}/cmake/version.cmake)
  endif()
  add_subdirectory(${COSSERAT_ROOT}/common ${CMAKE_CURRENT_BINARY_DIR}/common)
endif()
target_link_libraries(cosserat_dem_app cosserat_common)
if(TARGET cosserat_material AND TARGET cosserat_point)
  target_link_libraries(cosserat_dem_app cosserat_material cosserat_point)
  target_compile_definitions(cosserat_dem_app PUBLIC COSSERAT_DEM_WITH_MATERIAL=1)
endif()
deal_ii_setup_target(cosserat_dem_app)
# Vec<dim>{{x, y}} initialises std::array members with single braces.
target_compile_options(cosserat_dem_app PRIVATE -Wno-missing-braces)

add_executable(cosserat-dem app/cosserat_dem.cc)
target_link_libraries(cosserat-dem cosserat_dem_app)
deal_ii_setup_target(cosserat-dem)

if(COSSERAT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(dem_tests
    tests/test_contact.cc
    tests/test_contact_batch.cc
    tests/test_motion.cc
    tests/test_averaging.cc
    tests/test_experiments.cc
    tests/test_parameters.cc
    tests/test_reliability.cc
    tests/test_fidelity.cc
    tests/test_runs.cc
    tests/test_periodic.cc)
  target_link_libraries(dem_tests cosserat_dem_app GTest::gtest_main)
  deal_ii_setup_target(dem_tests)
  target_compile_options(dem_tests PRIVATE -Wno-missing-braces)
  target_compile_definitions(dem_tests PRIVATE
    COSSERAT_DEM_PARAMETER_DIR="${COSSERAT_ROOT}/parameters"
    COSSERAT_DEM_EXECUTABLE="$<TARGET_FILE:cosserat-dem>")
  add_dependencies(dem_tests cosserat-dem)
  # Sleeping OpenMP waits keep the tests fast on a loaded machine.
  gtest_discover_tests(dem_tests TEST_PREFIX "dem." DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" LABELS dem)
  # The LAMMPS tests run lmp on 2 MPI ranks: alone on the 2 cores, since
  # polling MPI ranks next to another test run several times slower.
  add_executable(dem_lammps_tests tests/test_lammps.cc)
  target_link_libraries(dem_lammps_tests cosserat_dem_app GTest::gtest_main)
  deal_ii_setup_target(dem_lammps_tests)
  target_compile_definitions(dem_lammps_tests PRIVATE
    COSSERAT_DEM_PARAMETER_DIR="${COSSERAT_ROOT}/parameters"
    COSSERAT_DEM_EXECUTABLE="$<TARGET_FILE:cosserat-dem>")
  add_dependencies(dem_lammps_tests cosserat-dem)
  gtest_discover_tests(dem_lammps_tests TEST_PREFIX "dem." DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" LABELS dem PROCESSORS 2)
endif()

if(COSSERAT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # The paired CPU-time comparison with LAMMPS (needs lmp at run time).
  add_executable(dem_lammps_paired benchmarks/lammps_paired.cc)
  target_link_libraries(dem_lammps_paired PRIVATE cosserat_dem_engine)
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(dem_lammps_paired PRIVATE ${cosserat_dem_engine_flags})
  endif()
  add_executable(dem_benchmark ${COSSERAT_ROOT}/benchmarks/dem_benchmark.cc)
  target_link_libraries(dem_benchmark PRIVATE cosserat_dem_engine benchmark::benchmark)
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(dem_benchmark PRIVATE ${cosserat_dem_engine_flags})
  endif()
endif()
