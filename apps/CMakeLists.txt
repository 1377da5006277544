add_executable(cosserat-point cosserat_point.cc)
target_link_libraries(cosserat-point cosserat_point)
cosserat_setup_target(cosserat-point)

add_executable(cosserat cosserat.cc)
target_link_libraries(cosserat cosserat_fe)
cosserat_setup_target(cosserat)
