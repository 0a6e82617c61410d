# kernel/: the PBD cloth kernels, pure C++ (no SystemC). The reference must be
# bit-exact with the paper's algorithm: no contraction into FMA, no fast-math.
add_library(clothsoc_kernel
  grid.cpp
  metrics.cpp
  normals.cpp
  pbd.cpp
  sweep.cpp
  reference.cpp
  variants.cpp
  scene.cpp
  scene_keys.cpp
  skip.cpp
  state.cpp
)
target_include_directories(clothsoc_kernel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_kernel PUBLIC Eigen3::Eigen)
target_link_libraries(clothsoc_kernel PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(clothsoc_kernel PRIVATE -ffp-contract=off -fno-fast-math)
# The hot loops are written to vectorise: let the compiler use this CPU's vector
# units. Bit-exactness does not depend on the vector width (no contraction, no
# reassociation), so results are the same with the option off.
option(CLOTHSOC_NATIVE_ARCH "Compile the kernels for this machine's CPU (-march=native)" ON)
if(CLOTHSOC_NATIVE_ARCH)
  target_compile_options(clothsoc_kernel PRIVATE -march=native)
endif()
# Eigen's allocator depends on its alignment setting, which depends on the vector
# ISA: fix it for every user of kernel/, so objects built with and without
# -march=native allocate and free Eigen arrays alike.
target_compile_definitions(clothsoc_kernel PUBLIC EIGEN_MAX_ALIGN_BYTES=64 EIGEN_MAX_STATIC_ALIGN_BYTES=64)
target_compile_options(clothsoc_kernel PRIVATE $<$<CONFIG:Release>:-O3>)
# The metrics' square roots vectorise only without errno (their arguments are never
# negative, so the results are the same).
set_source_files_properties(metrics.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
clothsoc_warnings(clothsoc_kernel)
# The converged double-precision reference of the run-time-against-error study.
target_sources(clothsoc_kernel PRIVATE converged.cpp)
