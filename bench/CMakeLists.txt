# bench/: speed and memory figures (Google Benchmark). Benchmarks report; tests assert.
find_package(benchmark CONFIG REQUIRED)
