# The layering check (check_layers.cmake): once at configure time, and on every
# build as a target of ALL, so an include that breaks a rule fails the build.
execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
                RESULT_VARIABLE _clothsoc_layers_result)
if(NOT _clothsoc_layers_result EQUAL 0)
  message(FATAL_ERROR "the layering check failed (above)")
endif()
add_custom_target(check_layers ALL
                  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
                  COMMENT "Checking the layers' includes"
                  VERBATIM)
