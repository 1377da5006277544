# Helpers shared by the tests and the benchmarks (random states and increments).
add_library(cosserat_testing INTERFACE)
target_include_directories(cosserat_testing INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(cosserat_testing INTERFACE cosserat_material_core)
