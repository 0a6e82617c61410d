# The tests mirror the tree: kernel/ (physics), hls/ (the estimator), model/ (the
# SystemC modules), tb/ (the SoC end to end), cli/ (the clothsim command line),
# scripts/ and bench/ (the scripts and studies).

# The GoogleTest main that runs the tests inside sc_main (see sc_gtest_main.cpp). An
# object library, so its sc_main is always linked in (libsystemc's main calls it).
add_library(clothsoc_sc_gtest_main OBJECT ${PROJECT_SOURCE_DIR}/tb/testing/sc_gtest_main.cpp)
target_link_libraries(clothsoc_sc_gtest_main PUBLIC SystemC::systemc GTest::gtest)
clothsoc_warnings(clothsoc_sc_gtest_main)

# clothsoc_test(name SOURCES ... LIBS ... [NO_SYSTEMC] [SCENES]): one binary, each case
# its own CTest test (a fresh process: SystemC elaborates once per process).
# NO_SYSTEMC tests (kernel/, hls/) link GoogleTest's own main, not SystemC. SCENES:
# CLOTHSOC_SCENES_DIR names scenes/.
function(clothsoc_test name)
  cmake_parse_arguments(T "NO_SYSTEMC;SCENES" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(T_NO_SYSTEMC)
    target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS})
  else()
    target_link_libraries(${name} PRIVATE clothsoc_sc_gtest_main ${T_LIBS})
  endif()
  if(T_SCENES)
    target_compile_definitions(${name} PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  endif()
  target_compile_definitions(${name} PRIVATE CLOTHSOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  clothsoc_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# ---- kernel/: the PBD kernels, scenes, metrics, the converged reference, stress cases
clothsoc_test(kernel_state_test NO_SYSTEMC SOURCES kernel/state_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_metrics_test NO_SYSTEMC SOURCES kernel/metrics_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_reference_test NO_SYSTEMC SOURCES kernel/reference_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_pbd_test NO_SYSTEMC SCENES SOURCES kernel/pbd_test.cpp LIBS clothsoc_kernel)
# PbdKernel's fast path (kernel/sweep.hpp, the fused Jacobi) against its scalar path, bit for bit.
clothsoc_test(kernel_fast_test NO_SYSTEMC SCENES SOURCES kernel/fast_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_scene_test NO_SYSTEMC SCENES SOURCES kernel/scene_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_skip_test NO_SYSTEMC SCENES SOURCES kernel/skip_test.cpp LIBS clothsoc_kernel)
clothsoc_test(kernel_converged_test NO_SYSTEMC SOURCES kernel/converged_test.cpp LIBS clothsoc_kernel)
# The numerical-stability stress cases, fast versions (docs/stress.md; the long ones are bench/stress).
clothsoc_test(kernel_stress_test NO_SYSTEMC SCENES SOURCES kernel/stress_test.cpp LIBS clothsoc_kernel)

# ---- hls/: the estimator, without SystemC
clothsoc_test(hls_memory_test NO_SYSTEMC SOURCES hls/memory_test.cpp LIBS clothsoc_hls)
clothsoc_test(hls_variants_test NO_SYSTEMC SOURCES hls/variants_test.cpp LIBS clothsoc_hls)
clothsoc_test(hls_registry_test NO_SYSTEMC SOURCES hls/registry_test.cpp LIBS clothsoc_hls)
# docs/new-variant.md: its code is the tree's, its tables the model's.
clothsoc_test(hls_new_variant_test NO_SYSTEMC SOURCES hls/new_variant_test.cpp LIBS clothsoc_hls)
# The textbook datapath in the designs; docs/textbook-hw.md's tables are its.
clothsoc_test(hls_textbook_test NO_SYSTEMC SOURCES hls/textbook_test.cpp LIBS clothsoc_hls)

# ---- model/: the SystemC modules
clothsoc_test(systemc_smoke_test SOURCES model/systemc_smoke_test.cpp LIBS clothsoc_model)
clothsoc_test(model_regs_test SOURCES model/regs_test.cpp LIBS clothsoc_model)
clothsoc_test(model_onchip_buffer_test SOURCES model/onchip_buffer_test.cpp LIBS clothsoc_model)
clothsoc_test(model_bus_test SOURCES model/bus_test.cpp LIBS clothsoc_model)
clothsoc_test(model_busy_intervals_test SOURCES model/busy_intervals_test.cpp LIBS clothsoc_model)
clothsoc_test(model_protocol_checker_test SOURCES model/protocol_checker_test.cpp LIBS clothsoc_model)

# ---- tb/: the SoC end to end (host, interconnect, DDR, accelerator)
clothsoc_test(soc_test SCENES SOURCES tb/soc_test.cpp LIBS clothsoc_tb)
clothsoc_test(soc_textbook_test SCENES SOURCES tb/soc_textbook_test.cpp LIBS clothsoc_tb)
# The output files (tb/output.hpp): checked writes, sets, stale temporaries.
clothsoc_test(output_test NO_SYSTEMC SOURCES tb/output_test.cpp LIBS clothsoc_tb_io)
# "Did you mean" for misspelt options, commands, variants, scenes and kernels (tb/suggest.hpp).
clothsoc_test(suggest_test NO_SYSTEMC SOURCES tb/suggest_test.cpp LIBS clothsoc_tb_io)

# ---- the layering check (cmake/check_layers.cmake) refuses what it must
add_test(NAME layers.check_refuses_violations
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/layers_test.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/layers_work)
set_tests_properties(layers.check_refuses_violations PROPERTIES TIMEOUT 60)

# ---- scripts/: the bootstrap's failure paths, each with its own deps folder so the
# real one is never touched
foreach(case checksum_mismatch unreachable_source missing_compiler missing_tarball bad_option)
  add_test(NAME bootstrap.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/bootstrap_test.sh ${case}
                   ${CMAKE_CURRENT_BINARY_DIR}/bootstrap_${case})
  set_tests_properties(bootstrap.${case} PROPERTIES TIMEOUT 120)
endforeach()

# The frame renderer (scripts/render_frames.py, Debian's python3-matplotlib) on a tiny generated dump.
add_test(NAME render_frames.smoke
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/render_frames_test.py
                 ${PROJECT_SOURCE_DIR}/scripts/render_frames.py ${CMAKE_CURRENT_BINARY_DIR}/render_smoke)
set_tests_properties(render_frames.smoke PROPERTIES TIMEOUT 120)

# The sweep plot (scripts/plot_sweep.py) on generated reports: good and bad input.
add_test(NAME plot_sweep.smoke
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/plot_sweep_test.py
                 ${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py ${CMAKE_CURRENT_BINARY_DIR}/plot_sweep_work)
set_tests_properties(plot_sweep.smoke PROPERTIES TIMEOUT 120)

# The Pareto plot's labels (scripts/plot_pareto.py) on generated crowded and sparse
# reports: no two drawn labels overlap, the ones left out are counted in the caption.
add_test(NAME plot_pareto.labels
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/plot_pareto_labels_test.py
                 ${PROJECT_SOURCE_DIR}/scripts/plot_pareto.py ${CMAKE_CURRENT_BINARY_DIR}/plot_pareto_labels)
set_tests_properties(plot_pareto.labels PROPERTIES TIMEOUT 120)

# ---- cli/: the clothsim command line (cli/clothsim_cli_test.sh), one test per case,
# each in its own work folder.
foreach(case dump_format trains_identical soc_matches_native sweep_report sweep_scene default_job run_report progress sigint_report skip_latency sleep_latency timing_only non_finite_report drape_targets vcd_trace vcd_levels threads_identical default_dump_frame bad_options hostile_options non_finite_status sweep_non_finite scene_file_limits size_limits
             unwritable_dump no_partial_dump full_disk stale_temporaries outputs_one_set
             list_scenes textbook_scenes render mesh_builds_accelerator one_line_errors new_variant_tutorial)
  add_test(NAME clothsim_cli.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/clothsim_cli_test.sh ${case} $<TARGET_FILE:clothsim>
                   ${CMAKE_CURRENT_BINARY_DIR}/cli_${case} ${PROJECT_SOURCE_DIR}/scripts)
  set_tests_properties(clothsim_cli.${case} PROPERTIES TIMEOUT 300)
endforeach()
# full_disk mounts a tmpfs: skipped (77) where mount is not permitted.
set_tests_properties(clothsim_cli.full_disk PROPERTIES SKIP_RETURN_CODE 77)
# Every variant's trace opened by GTKWave under Xvfb from a copy elsewhere: the
# whole run fitted, the markers, the signals, the phases by name (cli/gtkwave_view_test.py).
add_test(NAME gtkwave_view
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/gtkwave_view_test.py $<TARGET_FILE:clothsim>
                 ${CMAKE_CURRENT_BINARY_DIR}/gtkwave_view)
set_tests_properties(gtkwave_view PROPERTIES TIMEOUT 300)

# ---- bench/: the studies' scripts on tiny grids
# The model-fidelity study (bench/fidelity.py, docs/fidelity.md).
add_test(NAME fidelity.smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/fidelity_smoke.sh $<TARGET_FILE:clothsim>
                 ${PROJECT_SOURCE_DIR}/bench/fidelity.py ${CMAKE_CURRENT_BINARY_DIR}/fidelity_smoke)
set_tests_properties(fidelity.smoke PROPERTIES TIMEOUT 120)
# Every command README.md and docs/*.md show, read from them and run as a reader
# would (with the shorter frame counts their doc-test comments give); the docs
# name the benchmarks, so only with them.
if(CLOTHSOC_BUILD_BENCH)
  add_test(NAME docs.commands
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/doc_commands_test.py ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/doc_commands --clothsim $<TARGET_FILE:clothsim>)
  set_tests_properties(docs.commands PROPERTIES TIMEOUT 900)
endif()

# Every design on a textbook scene against the CPU (bench/textbook_designs.py, docs/textbook-designs.md).
add_test(NAME textbook_designs.smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/textbook_designs_smoke.sh $<TARGET_FILE:clothsim>
                 ${PROJECT_SOURCE_DIR}/bench/textbook_designs.py ${CMAKE_CURRENT_BINARY_DIR}/textbook_designs_smoke)
set_tests_properties(textbook_designs.smoke PROPERTIES TIMEOUT 300)
# The SoC model's cost against the native kernel (bench/soc_bench.py, docs/bench-soc.md).
add_test(NAME soc_bench.smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/soc_bench_smoke.sh $<TARGET_FILE:clothsim>
                 ${PROJECT_SOURCE_DIR}/bench/soc_bench.py ${CMAKE_CURRENT_BINARY_DIR}/soc_bench_smoke)
set_tests_properties(soc_bench.smoke PROPERTIES TIMEOUT 120)

# The run-time-against-error study (bench/pareto, docs/pareto.md) on a quick 16x16 grid;
# pareto is a bench target, so only with the benchmarks.
if(CLOTHSOC_BUILD_BENCH)
  add_test(NAME pareto.smoke
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/pareto_smoke.py $<TARGET_FILE:pareto>
                   ${PROJECT_SOURCE_DIR}/scripts/plot_pareto.py ${CMAKE_CURRENT_BINARY_DIR}/pareto_smoke
                   $<TARGET_FILE:clothsim> ${PROJECT_SOURCE_DIR}/scenes)
  set_tests_properties(pareto.smoke PROPERTIES TIMEOUT 300)
  # The stress study's JSON report (bench/stress, docs/stress.md): checked and atomic.
  add_test(NAME stress.smoke
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/stress_smoke.sh $<TARGET_FILE:stress>
                   ${CMAKE_CURRENT_BINARY_DIR}/stress_smoke)
  set_tests_properties(stress.smoke PROPERTIES TIMEOUT 120)
  # The XPBD study (bench/xpbd, docs/xpbd.md): its table, its JSON, its refusals.
  add_test(NAME xpbd.smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/xpbd_smoke.sh $<TARGET_FILE:xpbd>
                                   ${CMAKE_CURRENT_BINARY_DIR}/xpbd_smoke)
  set_tests_properties(xpbd.smoke PROPERTIES TIMEOUT 120)
endif()
