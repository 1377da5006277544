# Boundary-value problems: one file each, registered at its end with
# COSSERAT_REGISTER_PROBLEM. Every .cc here is compiled, so a new problem
# touches this folder and parameters/ only. Shared, so the registrations are
# kept.
file(GLOB _problem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cosserat_problems SHARED ${_problem_sources})
target_link_libraries(cosserat_problems cosserat_material)
cosserat_setup_target(cosserat_problems)
