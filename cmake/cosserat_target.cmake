# deal_ii_setup_target plus the project's own warning settings (deal.II's
# flags enable -Wmissing-braces, which std::array initialisers trip).
macro(cosserat_setup_target _target)
  deal_ii_setup_target(${_target})
  set_property(TARGET ${_target} APPEND_STRING PROPERTY COMPILE_FLAGS " -Wno-missing-braces")
endmacro()
