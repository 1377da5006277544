# Version and commit of the build, for the programs' --version. The commit is
# read at every build (not only at configure time), so it follows new commits;
# the generated source is rewritten only when the text changes.
set(COSSERAT_VERSION "0.1.0")
set(_version_source ${CMAKE_BINARY_DIR}/generated/cosserat_version.cc)
add_custom_target(cosserat_version_source
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_LIST_DIR}/.. -DOUTPUT=${_version_source}
          -DVERSION=${COSSERAT_VERSION} -P ${CMAKE_CURRENT_LIST_DIR}/write_version.cmake
  BYPRODUCTS ${_version_source}
  COMMENT "Version and commit for --version")
add_library(cosserat_version STATIC ${_version_source})
add_dependencies(cosserat_version cosserat_version_source)
target_include_directories(cosserat_version PUBLIC ${CMAKE_CURRENT_LIST_DIR}/..)
set_target_properties(cosserat_version PROPERTIES POSITION_INDEPENDENT_CODE ON)
