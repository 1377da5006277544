# Locate deal.II and make sure it has what the project needs; fail with a
# message that says what is missing and how to get it.
find_package(deal.II 9.4 QUIET
  HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
if(NOT deal.II_FOUND)
  message(FATAL_ERROR
    "deal.II 9.4 or newer was not found.\n"
    "On Debian 12 install it with: apt-get install -y libdeal.ii-dev\n"
    "or point DEAL_II_DIR to its installation.")
endif()

foreach(_feature MPI P4EST TRILINOS)
  if(NOT DEAL_II_WITH_${_feature})
    message(FATAL_ERROR
      "deal.II at ${DEAL_II_PATH} was configured without ${_feature}; "
      "cosserat needs deal.II with MPI, p4est and Trilinos "
      "(Debian's libdeal.ii-dev has all three).")
  endif()
endforeach()
