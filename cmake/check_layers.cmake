# The layering rules, checked on every build (cmake -DROOT=<tree> -P check_layers.cmake):
#   kernel/  the physics: no SystemC or TLM, nothing of hls/, model/, host/, tb/
#   hls/     the estimator: no SystemC or TLM, nothing of model/, host/, tb/ (kernel/ allowed)
#   model/   the SystemC modules: nothing of host/ or tb/
#   host/    talks to the SoC only through its socket and interrupt: of model/ only
#            the bus master and payload types (model/bus/axi_master.hpp, model/bus/axi.hpp)
#            and the accelerator's register map (model/accel/register_map.hpp)
# A violation stops with one line per offending include (file:line: the include, the rule).
if(NOT DEFINED ROOT)
  message(FATAL_ERROR "check_layers.cmake: pass -DROOT=<source tree>")
endif()

set(_violations "")
function(_check_layer layer forbidden_regex allowed_regex rule)
  file(GLOB_RECURSE _files LIST_DIRECTORIES false "${ROOT}/${layer}/*.hpp" "${ROOT}/${layer}/*.cpp"
       "${ROOT}/${layer}/*.h" "${ROOT}/${layer}/*.cc")
  foreach(_f IN LISTS _files)
    file(STRINGS "${_f}" _lines REGEX "^[ \t]*#[ \t]*include")
    foreach(_line IN LISTS _lines)
      if(_line MATCHES "${forbidden_regex}" AND NOT (allowed_regex AND _line MATCHES "${allowed_regex}"))
        file(RELATIVE_PATH _rel "${ROOT}" "${_f}")
        string(STRIP "${_line}" _inc)
        list(APPEND _violations "${_rel}: ${_inc}: ${rule}")
      endif()
    endforeach()
  endforeach()
  set(_violations "${_violations}" PARENT_SCOPE)
endfunction()

set(_systemc "[<\"](systemc|systemc\\.h|tlm|tlm\\.h|tlm_utils/|sysc/|tlm_core/)")
_check_layer(kernel "${_systemc}|\"(hls|model|host|tb)/" ""
             "kernel/ is pure C++: no SystemC, TLM, hls/, model/, host/ or tb/")
_check_layer(hls "${_systemc}|\"(model|host|tb)/" "" "hls/ is the SystemC-free estimator: no SystemC, TLM, model/, host/ or tb/")
_check_layer(model "\"(host|tb)/" "" "model/ knows buses, memories and time: nothing of host/ or tb/")
_check_layer(host "\"(model|tb)/" "\"model/(bus/axi_master|bus/axi|accel/register_map)\\.hpp\""
             "host/ reaches the SoC through its bus master and the register map only")

if(_violations)
  list(LENGTH _violations _n)
  string(REPLACE ";" "\n  " _text "${_violations}")
  message(FATAL_ERROR "layering: ${_n} include(s) break the rules (cmake/check_layers.cmake):\n  ${_text}")
endif()
