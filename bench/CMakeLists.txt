# bench/: speed and memory figures (Google Benchmark). Benchmarks report; tests assert.
find_package(benchmark CONFIG REQUIRED)

add_executable(kernel_bench kernel_bench.cpp)
target_link_libraries(kernel_bench PRIVATE clothsoc_kernel benchmark::benchmark)
clothsoc_warnings(kernel_bench)
