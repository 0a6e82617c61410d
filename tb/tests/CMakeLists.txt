# The GoogleTest main that runs the tests inside sc_main (see sc_gtest_main.cpp). An
# object library, so its sc_main is always linked in (libsystemc's main calls it).
add_library(clothsoc_sc_gtest_main OBJECT ${PROJECT_SOURCE_DIR}/tb/testing/sc_gtest_main.cpp)
target_link_libraries(clothsoc_sc_gtest_main PUBLIC SystemC::systemc GTest::gtest)
clothsoc_warnings(clothsoc_sc_gtest_main)

# clothsoc_test(name SOURCES ... LIBS ... [NO_SYSTEMC]): one binary, each case its own
# CTest test. NO_SYSTEMC tests (kernel/) link GoogleTest's own main, not SystemC.
function(clothsoc_test name)
  cmake_parse_arguments(T "NO_SYSTEMC" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(T_NO_SYSTEMC)
    target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS})
  else()
    target_link_libraries(${name} PRIVATE clothsoc_sc_gtest_main ${T_LIBS})
  endif()
  clothsoc_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

clothsoc_test(systemc_smoke_test SOURCES systemc_smoke_test.cpp LIBS clothsoc_model)
clothsoc_test(model_regs_test SOURCES model_regs_test.cpp LIBS clothsoc_model)
clothsoc_test(model_memory_test SOURCES model_memory_test.cpp LIBS clothsoc_model)
clothsoc_test(model_bus_test SOURCES model_bus_test.cpp LIBS clothsoc_model)
clothsoc_test(kernel_state_test NO_SYSTEMC SOURCES kernel_state_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_metrics_test NO_SYSTEMC SOURCES kernel_metrics_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_reference_test NO_SYSTEMC SOURCES kernel_reference_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_pbd_test NO_SYSTEMC SOURCES kernel_pbd_test.cpp LIBS clothsoc_kernel)
target_compile_definitions(kernel_pbd_test PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
clothsoc_test(kernel_scene_test NO_SYSTEMC SOURCES kernel_scene_test.cpp LIBS clothsoc_kernel)
target_compile_definitions(kernel_scene_test PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
clothsoc_test(kernel_skip_test NO_SYSTEMC SOURCES kernel_skip_test.cpp LIBS clothsoc_kernel)
target_compile_definitions(kernel_skip_test PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

# The bootstrap script's failure paths, each with its own deps folder so the real
# one is never touched.
foreach(case checksum_mismatch unreachable_source missing_compiler missing_tarball bad_option)
  add_test(NAME bootstrap.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bootstrap_test.sh ${case} ${CMAKE_CURRENT_BINARY_DIR}/bootstrap_${case})
  set_tests_properties(bootstrap.${case} PROPERTIES TIMEOUT 120)
endforeach()

# The frame renderer (scripts/render_frames.py, Debian's python3-matplotlib) on a tiny generated dump.
add_test(NAME render_frames.smoke COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/render_frames_test.py ${PROJECT_SOURCE_DIR}/scripts/render_frames.py ${CMAKE_CURRENT_BINARY_DIR}/render_smoke)
set_tests_properties(render_frames.smoke PROPERTIES TIMEOUT 120)

# The clothsim command line (tests/clothsim_cli_test.sh), one test per case, each in
# its own work folder.
foreach(case dump_format soc_matches_native sweep_report default_job run_report progress sigint_report skip_latency sleep_latency timing_only non_finite_report drape_targets vcd_trace vcd_levels threads_identical default_dump_frame bad_options unwritable_dump no_partial_dump
             list_scenes textbook_scenes render mesh_builds_accelerator one_line_errors)
  add_test(NAME clothsim_cli.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clothsim_cli_test.sh ${case} $<TARGET_FILE:clothsim>
                   ${CMAKE_CURRENT_BINARY_DIR}/cli_${case} ${PROJECT_SOURCE_DIR}/scripts)
  set_tests_properties(clothsim_cli.${case} PROPERTIES TIMEOUT 300)
endforeach()

# The SoC end to end (host, interconnect, DDR, accelerator).
clothsoc_test(soc_test SOURCES soc_test.cpp LIBS clothsoc_tb)
target_compile_definitions(soc_test PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

# The cycle model and the kernel variants.
clothsoc_test(model_variants_test SOURCES model_variants_test.cpp LIBS clothsoc_model)

# The model-fidelity study's script (bench/fidelity.py, docs/fidelity.md) on a tiny matrix.
add_test(NAME fidelity.smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fidelity_smoke.sh $<TARGET_FILE:clothsim>
                                     ${PROJECT_SOURCE_DIR}/bench/fidelity.py ${CMAKE_CURRENT_BINARY_DIR}/fidelity_smoke)
set_tests_properties(fidelity.smoke PROPERTIES TIMEOUT 120)

# The sweep plot (scripts/plot_sweep.py) on generated reports: good and bad input.
add_test(NAME plot_sweep.smoke COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_sweep_test.py ${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py ${CMAKE_CURRENT_BINARY_DIR}/plot_sweep_work)
set_tests_properties(plot_sweep.smoke PROPERTIES TIMEOUT 120)

# The converged double-precision reference (kernel/converged.hpp).
clothsoc_test(kernel_converged_test NO_SYSTEMC SOURCES kernel_converged_test.cpp LIBS clothsoc_kernel)

# The run-time-against-error study (bench/pareto, docs/pareto.md) on a quick 16x16 grid;
# pareto is a bench target, so only with the benchmarks.
if(CLOTHSOC_BUILD_BENCH)
  add_test(NAME pareto.smoke COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pareto_smoke.py $<TARGET_FILE:pareto>
                                     ${PROJECT_SOURCE_DIR}/scripts/plot_pareto.py ${CMAKE_CURRENT_BINARY_DIR}/pareto_smoke)
  set_tests_properties(pareto.smoke PROPERTIES TIMEOUT 300)
endif()

# The numerical-stability stress cases, fast versions (docs/stress.md; the long ones are bench/stress).
clothsoc_test(kernel_stress_test NO_SYSTEMC SOURCES kernel_stress_test.cpp LIBS clothsoc_kernel)
target_compile_definitions(kernel_stress_test PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
