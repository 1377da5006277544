cmake_minimum_required(VERSION 3.13)

include(cmake/ccache.cmake)
include(cmake/find_dealii.cmake)

# Release unless asked otherwise; before deal.II's set-up, which would
# otherwise choose its own default (Debug).
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# deal.II fixes the compiler and its flags; it must be set up before project().
deal_ii_initialize_cached_variables()
project(cosserat LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# deal.II empties the per-configuration flags and gives its own targets its
# own; the targets without deal.II (the material core, its tests and
# benchmarks, the DEM engine) get CMake's usual ones, so that the build type
# decides the optimisation of every target.
if(CMAKE_CXX_FLAGS_RELEASE STREQUAL "")
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
endif()
if(CMAKE_CXX_FLAGS_DEBUG STREQUAL "")
  set(CMAKE_CXX_FLAGS_DEBUG "-g")
endif()

option(COSSERAT_BUILD_TESTS "Build the unit and regression tests" ON)
option(COSSERAT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(COSSERAT_BUILD_DEM "Build the discrete-element module" ON)

include(cmake/cosserat_target.cmake)
include(cmake/version.cmake)
enable_testing()

# One library per folder, in the order they depend on each other.
add_subdirectory(common)
add_subdirectory(material)
add_subdirectory(abaqus)
add_subdirectory(point)
add_subdirectory(element)
add_subdirectory(problems)
add_subdirectory(postprocess)
add_subdirectory(solver)
add_subdirectory(apps)
add_subdirectory(tests/testing)
if(COSSERAT_BUILD_DEM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem/CMakeLists.txt)
  add_subdirectory(dem)
endif()
if(COSSERAT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(COSSERAT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
