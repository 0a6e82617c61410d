# model/: the SystemC/TLM modules, by concern: bus/ (AXI payload extension,
# master, interconnect, activity observers), mem/ (DDR, on-chip buffer ports),
# accel/ (control registers, the accelerator, the cycle stepper, its clock).
# Knows buses, memories and time, not physics: it runs kernels through
# kernel/'s interface and times them with hls/'s schedules.
add_library(clothsoc_model
  bus/axi.cpp bus/axi_master.cpp bus/interconnect.cpp bus/protocol_checker.cpp
  mem/busy_intervals.cpp mem/ddr.cpp mem/onchip_buffer.cpp
  accel/accelerator.cpp accel/clock.cpp accel/control_regs.cpp accel/cycle_stepper.cpp
)
target_include_directories(clothsoc_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_model PUBLIC SystemC::systemc clothsoc_hls clothsoc_kernel)
clothsoc_warnings(clothsoc_model)
