# The finite-element application: kinematics, problems, solver.
add_library(cosserat_fe SHARED
  ${PROJECT_SOURCE_DIR}/element/generalized_strain.cc
  ${PROJECT_SOURCE_DIR}/problems/problem.cc
  ${PROJECT_SOURCE_DIR}/problems/biaxial_test.cc
  fe_parameters.cc
  step_controller.cc
  linear_solver.cc
  assembly.cc
  cosserat_solver.cc
  fe_output.cc
  run.cc
  fe_application.cc)
target_link_libraries(cosserat_fe cosserat_material)
cosserat_setup_target(cosserat_fe)
