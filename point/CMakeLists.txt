add_library(cosserat_point STATIC
  element_test.cc
  element_test_output.cc
  element_test_parameters.cc)
target_link_libraries(cosserat_point cosserat_material)
cosserat_setup_target(cosserat_point)
