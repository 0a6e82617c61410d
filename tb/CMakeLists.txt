# tb/: the testbench, the simulation binary and the tests. It wires the layers
# together and measures; it holds no model or physics of its own.
# The testbench's pieces, in two libraries: what needs no SystemC (native runs,
# dumps, reports, atomic outputs, child processes, the progress line), which
# bench/ links too, and the SoC side (the wired SoC, its runs, traces, the sweep).
add_library(clothsoc_tb_io STATIC
  dump.cpp
  native_run.cpp
  output.cpp
  process.cpp
  progress.cpp
  report.cpp
  suggest.cpp
)
target_include_directories(clothsoc_tb_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_tb_io PUBLIC clothsoc_kernel PRIVATE nlohmann_json::nlohmann_json)
clothsoc_warnings(clothsoc_tb_io)

add_library(clothsoc_tb STATIC
  messages.cpp
  soc.cpp
  soc_run.cpp
  sweep.cpp
  trace.cpp
)
target_include_directories(clothsoc_tb PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_tb PUBLIC clothsoc_tb_io clothsoc_model clothsoc_host clothsoc_hls clothsoc_kernel
                                  PRIVATE nlohmann_json::nlohmann_json)
clothsoc_warnings(clothsoc_tb)

add_executable(clothsim clothsim.cpp)
target_link_libraries(clothsim PRIVATE clothsoc_tb CLI11::CLI11)
target_compile_definitions(clothsim PRIVATE CLOTHSOC_VERSION="${PROJECT_VERSION}"
                                            CLOTHSOC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
                                            CLOTHSOC_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
clothsoc_warnings(clothsim)

if(CLOTHSOC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
