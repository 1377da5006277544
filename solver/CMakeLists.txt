# The finite-element solver: setup, constraints, assembly, linear solver,
# Newton with path following, step control, output and checkpoints.
file(GLOB _solver_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cosserat_solver SHARED ${_solver_sources})
find_package(ZLIB REQUIRED)
target_link_libraries(cosserat_solver cosserat_postprocess cosserat_problems cosserat_element cosserat_material
                      ZLIB::ZLIB)
cosserat_setup_target(cosserat_solver)
