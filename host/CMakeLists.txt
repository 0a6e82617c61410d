# host/: the host CPU model. It talks to the SoC only through its TLM socket and
# its interrupt line, so it depends on SystemC/TLM and nothing of model/'s insides.
add_library(clothsoc_host INTERFACE)
target_include_directories(clothsoc_host INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(clothsoc_host INTERFACE SystemC::systemc)
