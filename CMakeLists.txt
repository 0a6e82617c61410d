cmake_minimum_required(VERSION 3.22)
project(clothsoc VERSION 0.1.0 DESCRIPTION "SystemC TLM-2.0 model of a PBD cloth accelerator SoC" LANGUAGES CXX)

# SystemC's API check symbol encodes the C++ standard: SystemC must be built with
# this same value (scripts/bootstrap.sh does so).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# IEEE float as written, everywhere: no contraction into FMA (GCC's default for
# C++ is 'fast'), so the reference kernel and the values tests compute by hand
# are bit-exact with the paper's algorithm.
add_compile_options(-ffp-contract=off)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLOTHSOC_WERROR "Treat compiler warnings as errors" OFF)
option(CLOTHSOC_BUILD_TESTS "Build the tests" ON)
option(CLOTHSOC_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)

include(cmake/ClothsocSystemC.cmake)
include(cmake/ClothsocWarnings.cmake)

find_package(Eigen3 3.3 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)

if(CLOTHSOC_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  include(GoogleTest)
endif()

# One library per layer of the design: kernel (physics, no SystemC), hls (the
# accelerator estimator, no SystemC), model (SystemC modules: bus, memories,
# accelerator), host (the CPU model), tb (testbench, simulation binary, tests).
# cmake/ClothsocLayers.cmake checks at configure time that each layer includes
# only what it may.
include(cmake/ClothsocLayers.cmake)
add_subdirectory(kernel)
add_subdirectory(hls)
add_subdirectory(model)
add_subdirectory(host)
add_subdirectory(tb)
if(CLOTHSOC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
