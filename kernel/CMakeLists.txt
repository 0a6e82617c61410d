# kernel/: the PBD cloth kernels, pure C++ (no SystemC). The reference must be
# bit-exact with the paper's algorithm: no contraction into FMA, no fast-math.
add_library(clothsoc_kernel
  state.cpp
)
target_include_directories(clothsoc_kernel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_kernel PUBLIC Eigen3::Eigen)
target_compile_options(clothsoc_kernel PRIVATE -ffp-contract=off -fno-fast-math)
clothsoc_warnings(clothsoc_kernel)
