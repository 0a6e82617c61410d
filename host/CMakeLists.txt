# host/: the host CPU model. It talks to the SoC only through its bus port (an
# AXI master from model/) and its interrupt line; the register map it programs
# is the accelerator's published interface (model/accel/register_map.hpp).
add_library(clothsoc_host STATIC host_cpu.cpp)
target_include_directories(clothsoc_host PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_host PUBLIC clothsoc_model)
clothsoc_warnings(clothsoc_host)
