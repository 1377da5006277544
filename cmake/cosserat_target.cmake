# deal_ii_setup_target plus the project's own warning settings. With
# COSSERAT_WARNINGS_AS_ERRORS (on in CI) a warning in the project's own code
# fails the build (deal_ii_setup_target includes deal.II's headers as system
# headers, so their warnings do not count).
option(COSSERAT_WARNINGS_AS_ERRORS "Treat warnings in the project's code as errors" OFF)
macro(cosserat_setup_target _target)
  deal_ii_setup_target(${_target})
  if(COSSERAT_WARNINGS_AS_ERRORS)
    target_compile_options(${_target} PRIVATE -Werror)
  endif()
endmacro()

# Targets without deal.II (the material core, its tests and benchmarks).
macro(cosserat_setup_plain_target _target)
  target_compile_options(${_target} PRIVATE -Wall -Wextra)
  if(COSSERAT_WARNINGS_AS_ERRORS)
    target_compile_options(${_target} PRIVATE -Werror)
  endif()
endmacro()
