# bench/: speed and memory figures (Google Benchmark). Benchmarks report; tests assert.
find_package(benchmark CONFIG REQUIRED)

add_executable(kernel_bench kernel_bench.cpp)
target_link_libraries(kernel_bench PRIVATE clothsoc_kernel benchmark::benchmark)
clothsoc_warnings(kernel_bench)

# Run time against error (docs/pareto.md): every variant at every solver budget,
# modelled cycles, native time and errors against a converged reference.
add_executable(pareto pareto.cpp)
# The hardware rows' cycles come from the SoC model, as clothsim run times a
# frame (one frame a point, each in a process of its own: tb::run_sweep).
target_link_libraries(pareto PRIVATE clothsoc_tb clothsoc_tb_io clothsoc_hls clothsoc_kernel CLI11::CLI11
                                     nlohmann_json::nlohmann_json)
target_compile_definitions(pareto PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
                                          CLOTHSOC_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
clothsoc_warnings(pareto)

# Numerical-stability stress cases (docs/stress.md): long runs and blow-up thresholds
# of every kernel on every scene. Reports figures; tb/tests/kernel/stress_test.cpp asserts.
add_executable(stress stress.cpp)
target_link_libraries(stress PRIVATE clothsoc_tb_io clothsoc_kernel CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(stress PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
clothsoc_warnings(stress)

# The XPBD effect (docs/xpbd.md): a compliant scene's stretch per family against
# the iteration count, XPBD beside PBD and the converged reference.
add_executable(xpbd xpbd.cpp)
target_link_libraries(xpbd PRIVATE clothsoc_tb_io clothsoc_kernel CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(xpbd PRIVATE CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
clothsoc_warnings(xpbd)
