# cosserat_discover_tests(TARGET LABELS l1 [l2...] [ENVIRONMENT v1=... [v2=...]])
# gtest_discover_tests with list-valued test properties: CMake 3.25's
# gtest_discover_tests splits every list given in PROPERTIES into separate
# arguments (LABELS "unit;material" becomes LABELS unit material), so the
# labels and the environment are set afterwards by an include file of the
# test directory that CTest reads after the discovered tests.
include(GoogleTest)
function(cosserat_discover_tests target)
  cmake_parse_arguments(arg "" "" "LABELS;ENVIRONMENT" ${ARGN})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 120)
  set(properties "LABELS [==[${arg_LABELS}]==]")
  if(arg_ENVIRONMENT)
    string(APPEND properties " ENVIRONMENT [==[${arg_ENVIRONMENT}]==]")
  endif()
  set(file "${CMAKE_CURRENT_BINARY_DIR}/${target}_properties.cmake")
  file(WRITE "${file}"
    "if(${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES ${properties})\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${file}")
endfunction()
