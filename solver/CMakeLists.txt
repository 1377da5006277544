# The finite-element application: kinematics, problems, solver.
add_library(cosserat_fe SHARED
  ${PROJECT_SOURCE_DIR}/element/generalized_strain.cc
  ${PROJECT_SOURCE_DIR}/problems/problem.cc
  ${PROJECT_SOURCE_DIR}/problems/biaxial_test.cc
  ${PROJECT_SOURCE_DIR}/problems/periodic_shear.cc
  ${PROJECT_SOURCE_DIR}/problems/simple_shear.cc
  ${PROJECT_SOURCE_DIR}/problems/void_ratio_field.cc
  fe_parameters.cc
  step_controller.cc
  linear_solver.cc
  assembly.cc
  cosserat_solver.cc
  fe_output.cc
  run.cc
  checkpoint.cc
  fe_application.cc)
find_package(ZLIB REQUIRED)
target_link_libraries(cosserat_fe cosserat_material ZLIB::ZLIB)
cosserat_setup_target(cosserat_fe)
