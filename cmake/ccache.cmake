# Use ccache when it is installed: rebuilds on CI and in the README commands
# are then mostly cache hits.
find_program(COSSERAT_CCACHE ccache)
if(COSSERAT_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${COSSERAT_CCACHE} CACHE STRING "" FORCE)
endif()
