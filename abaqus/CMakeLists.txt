# The Abaqus interface, both ways:
#   cosserat_abaqus_host: the UMAT host law (plain C++, dlopen), registered
#     as "abaqus umat" by umat_registration.cc, which joins the law library
#     cosserat_material like any other registration;
#   cosserat_abaqus (libcosserat_abaqus.so): the project's laws and element
#     as umat_ and uel_ for Abaqus, self-contained (the material core linked
#     in, nothing but umat_ and uel_ exported, no deal.II).
add_library(cosserat_abaqus_host STATIC umat_law.cc)
target_include_directories(cosserat_abaqus_host PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cosserat_abaqus_host cosserat_material_core ${CMAKE_DL_LIBS})
set_target_properties(cosserat_abaqus_host PROPERTIES POSITION_INDEPENDENT_CODE ON)
cosserat_setup_plain_target(cosserat_abaqus_host)

file(GLOB _export_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/export/*.cc)
add_library(cosserat_abaqus SHARED ${_export_sources})
target_include_directories(cosserat_abaqus PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cosserat_abaqus PRIVATE cosserat_material_core)
set_target_properties(cosserat_abaqus PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_options(cosserat_abaqus PRIVATE -Wl,--no-undefined
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/export/exports.map)
set_target_properties(cosserat_abaqus PROPERTIES LINK_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/export/exports.map)
cosserat_setup_plain_target(cosserat_abaqus)

# the registration, with the exported library as the default UMAT
target_sources(cosserat_material PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/umat_registration.cc)
target_link_libraries(cosserat_material cosserat_abaqus_host)
target_compile_definitions(cosserat_material PRIVATE
  COSSERAT_ABAQUS_LIBRARY="$<TARGET_FILE:cosserat_abaqus>")
add_dependencies(cosserat_material cosserat_abaqus)
