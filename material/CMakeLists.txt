# Two libraries, so that a new law is its own files and nothing else:
#   cosserat_material_core: the laws, their calibrations and the material-point
#     vocabulary; plain C++, no deal.II, usable by any host;
#   cosserat_material: the parameter-file layer on deal.II's ParameterHandler,
#     the registry, and each law's *_registration.cc (its entries and its
#     COSSERAT_REGISTER_LAW). Shared, so the static registrations are kept.
file(GLOB _material_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
file(GLOB _registrations CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_registration.cc)
set(_parameter_layer
  ${CMAKE_CURRENT_SOURCE_DIR}/law_registry.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/material_parameters.cc)
set(_core_sources ${_material_sources})
list(REMOVE_ITEM _core_sources ${_registrations} ${_parameter_layer})

add_library(cosserat_material_core STATIC ${_core_sources})
target_include_directories(cosserat_material_core PUBLIC ${PROJECT_SOURCE_DIR})
set_target_properties(cosserat_material_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
cosserat_setup_plain_target(cosserat_material_core)

add_library(cosserat_material SHARED ${_parameter_layer} ${_registrations})
target_link_libraries(cosserat_material cosserat_material_core cosserat_common)
cosserat_setup_target(cosserat_material)
