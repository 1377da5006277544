cmake_minimum_required(VERSION 3.13)

include(cmake/ccache.cmake)
include(cmake/find_dealii.cmake)

# deal.II fixes the compiler and its flags; it must be set up before project().
deal_ii_initialize_cached_variables()
project(cosserat LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COSSERAT_BUILD_TESTS "Build the unit and regression tests" ON)
option(COSSERAT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(COSSERAT_BUILD_DEM "Build the discrete-element module" ON)

include(cmake/cosserat_target.cmake)
include(cmake/version.cmake)
enable_testing()

add_subdirectory(material)
add_subdirectory(point)
add_subdirectory(solver)
add_subdirectory(apps)
if(COSSERAT_BUILD_DEM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem/CMakeLists.txt)
  add_subdirectory(dem)
endif()
if(COSSERAT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(COSSERAT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
