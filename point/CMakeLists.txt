# The material-point driver: strain, stress and mixed paths through one law
# (triaxial, biaxial, oedometric, isotropic), its parameters and outputs.
file(GLOB _point_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cosserat_point STATIC ${_point_sources})
target_link_libraries(cosserat_point cosserat_material)
cosserat_setup_target(cosserat_point)
