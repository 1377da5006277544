# Cosserat kinematics and the cell kernel: the strain matrix B of eq. 5.5,
# the quadrature-point history, the cell's residual and tangent of eq. 5.2,
# and the host of an Abaqus UEL in its place (abaqus_uel.h).
file(GLOB _element_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cosserat_element STATIC ${_element_sources})
target_link_libraries(cosserat_element cosserat_material_core cosserat_abaqus_host
  cosserat_common)
target_compile_definitions(cosserat_element PRIVATE
  COSSERAT_ABAQUS_LIBRARY="$<TARGET_FILE:cosserat_abaqus>")
set_target_properties(cosserat_element PROPERTIES POSITION_INDEPENDENT_CODE ON)
cosserat_setup_target(cosserat_element)
