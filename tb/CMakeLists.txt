# tb/: the testbench, the simulation binary and the tests. It wires the layers
# together and measures; it holds no model or physics of its own.
add_library(clothsoc_tb INTERFACE)
target_include_directories(clothsoc_tb INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_tb INTERFACE clothsoc_model clothsoc_host clothsoc_kernel)

add_executable(clothsim clothsim.cpp)
target_link_libraries(clothsim PRIVATE clothsoc_tb CLI11::CLI11)
target_compile_definitions(clothsim PRIVATE CLOTHSOC_VERSION="${PROJECT_VERSION}")
clothsoc_warnings(clothsim)

if(CLOTHSOC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
