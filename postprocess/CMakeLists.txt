# Postprocessors executed after every converged step
# (postprocess/postprocessor.h): every .cc here is compiled and registers
# itself. Shared, so the registrations are kept.
file(GLOB _postprocess_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cosserat_postprocess SHARED ${_postprocess_sources})
target_link_libraries(cosserat_postprocess cosserat_problems cosserat_element)
cosserat_setup_target(cosserat_postprocess)
