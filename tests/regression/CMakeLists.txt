add_test(NAME cosserat_point_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cosserat_point_cli.sh
          $<TARGET_FILE:cosserat-point> ${PROJECT_SOURCE_DIR})
