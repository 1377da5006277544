# The input and output layer the three programs share: parameter files and
# their messages, output directories, interrupts, available memory.
add_library(cosserat_common STATIC
  input_error.cc
  parameter_file.cc
  run_directory.cc
  interrupt.cc
  memory.cc
  plot.cc)
target_include_directories(cosserat_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cosserat_common cosserat_version)
set_target_properties(cosserat_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
cosserat_setup_target(cosserat_common)
