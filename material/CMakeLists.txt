# Laws and calibration: plain C++, no deal.II, so they compile fast and can
# be used by any host.
add_library(cosserat_material_core STATIC
  material_point.cc
  calibration.cc
  admissibility.cc
  hypoplastic_law.cc
  elastic_law.cc
  wu_law.cc
  wu_calibration.cc)
target_include_directories(cosserat_material_core PUBLIC ${PROJECT_SOURCE_DIR})
set_target_properties(cosserat_material_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(cosserat_material_core PRIVATE -O3)

# Parameter-file layer (registry, material sections) on deal.II's
# ParameterHandler. Shared, so the laws' static registrations are kept.
add_library(cosserat_material SHARED
  law_registry.cc
  builtin_laws.cc
  wu_registration.cc
  material_parameters.cc
  ${PROJECT_SOURCE_DIR}/common/input_error.cc
  ${PROJECT_SOURCE_DIR}/common/parameter_file.cc
  ${PROJECT_SOURCE_DIR}/common/run_directory.cc
  ${PROJECT_SOURCE_DIR}/common/interrupt.cc
  ${PROJECT_SOURCE_DIR}/common/memory.cc)
target_include_directories(cosserat_material PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cosserat_material cosserat_material_core cosserat_version)
cosserat_setup_target(cosserat_material)
