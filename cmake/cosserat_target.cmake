# deal_ii_setup_target plus the project's own warning settings (deal.II's
# flags enable -Wmissing-braces, which std::array initialisers trip).
macro(cosserat_setup_target _target)
  deal_ii_setup_target(${_target})
  target_compile_options(${_target} PRIVATE -Wno-missing-braces)
endmacro()
