# The command lines. cosserat_fe_application (parsing, validation, run) is a
# library so that the tests and benchmarks run exactly what `cosserat` runs.
add_library(cosserat_fe_application SHARED fe_command_line.cc)
target_link_libraries(cosserat_fe_application cosserat_solver)
cosserat_setup_target(cosserat_fe_application)

add_executable(cosserat cosserat.cc)
target_link_libraries(cosserat cosserat_fe_application)
cosserat_setup_target(cosserat)

add_executable(cosserat-point cosserat_point.cc)
target_link_libraries(cosserat-point cosserat_point)
cosserat_setup_target(cosserat-point)
