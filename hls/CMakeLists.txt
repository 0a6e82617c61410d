# hls/: the accelerator estimator, pure C++ (no SystemC): the device, buffer
# geometry and allocation, the timing framework (operators, dataflow, Vitis's
# loop rule), the frame schedule, the variant framework, the library of
# dataflow bodies designs compose, the registry, and one file per design in
# variants/ (picked up by the glob: a new design is a new file and a registry row).
file(GLOB CLOTHSOC_HLS_VARIANTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/variants/*.cpp)
add_library(clothsoc_hls
  buffer_allocator.cpp
  datapath.cpp
  library.cpp
  memory.cpp
  registry.cpp
  schedule.cpp
  timing.cpp
  variant.cpp
  ${CLOTHSOC_HLS_VARIANTS}
)
target_include_directories(clothsoc_hls PUBLIC ${PROJECT_SOURCE_DIR})
# kernel/ for the constraint colouring the coloured designs' loops follow.
target_link_libraries(clothsoc_hls PUBLIC clothsoc_kernel)
clothsoc_warnings(clothsoc_hls)
