# The input and output layer the three programs share: parameter files and
# their messages, output directories and their locks, checked file writing,
# interrupts, available memory.
add_library(cosserat_common STATIC
  input_error.cc
  exit_status.cc
  parameter_file.cc
  run_directory.cc
  output_file.cc
  file_manifest.cc
  interrupt.cc
  memory.cc
  collective_output.cc
  plot.cc
  text.cc
  csv_table.cc
  vtu_reader.cc
  void_ratio_range.cc)
target_include_directories(cosserat_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(ZLIB REQUIRED)
target_link_libraries(cosserat_common cosserat_version ZLIB::ZLIB)
set_target_properties(cosserat_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
cosserat_setup_target(cosserat_common)
