# model/: SystemC modules (bus, memories, accelerator). Knows buses, memories and
# time, not physics: it runs kernels through kernel/'s interface only.
add_library(clothsoc_model
  accelerator.cpp
  clock.cpp
  cycle_stepper.cpp
  control_regs.cpp onchip_memory.cpp buffer_allocator.cpp
  axi.cpp axi_master.cpp ddr.cpp interconnect.cpp
  schedule.cpp
  timing.cpp
  variants.cpp
)
target_include_directories(clothsoc_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_model PUBLIC SystemC::systemc clothsoc_kernel)
clothsoc_warnings(clothsoc_model)
