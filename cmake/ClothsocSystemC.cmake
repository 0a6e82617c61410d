# Finds SystemC 3.0 (with TLM) and checks that it was built for this project's C++
# standard. Search order: SYSTEMC_HOME, CMAKE_PREFIX_PATH, then the project-local
# prefix that scripts/bootstrap.sh builds, keyed on compiler and standard.

set(CLOTHSOC_SYSTEMC_VERSION 3.0.1)
set(_clothsoc_systemc_local
    "${PROJECT_SOURCE_DIR}/.deps/systemc-${CLOTHSOC_SYSTEMC_VERSION}-${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}-cxx${CMAKE_CXX_STANDARD}-Release")
if(DEFINED ENV{CLOTHSOC_DEPS_DIR})
  set(_clothsoc_systemc_local
      "$ENV{CLOTHSOC_DEPS_DIR}/systemc-${CLOTHSOC_SYSTEMC_VERSION}-${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}-cxx${CMAKE_CXX_STANDARD}-Release")
endif()

find_package(SystemCLanguage 3.0 CONFIG HINTS "$ENV{SYSTEMC_HOME}" "${_clothsoc_systemc_local}")
if(NOT SystemCLanguage_FOUND)
  message(FATAL_ERROR
    "SystemC 3.0 not found (looked in SYSTEMC_HOME, CMAKE_PREFIX_PATH and ${_clothsoc_systemc_local}).\n"
    "Fix: run scripts/bootstrap.sh (it builds SystemC ${CLOTHSOC_SYSTEMC_VERSION} for this compiler, "
    "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}), or set SYSTEMC_HOME to a SystemC 3.0 install "
    "built with CMake and -DCMAKE_CXX_STANDARD=${CMAKE_CXX_STANDARD}.")
endif()
if(NOT "${SystemC_CXX_STANDARD}" STREQUAL "${CMAKE_CXX_STANDARD}")
  message(FATAL_ERROR
    "The SystemC in ${SystemCLanguage_DIR} was built for C++${SystemC_CXX_STANDARD}; this project uses "
    "C++${CMAKE_CXX_STANDARD}. SystemC's API check symbol encodes the standard, so the link would fail.\n"
    "Fix: rebuild SystemC with -DCMAKE_CXX_STANDARD=${CMAKE_CXX_STANDARD} (scripts/bootstrap.sh does).")
endif()
message(STATUS "SystemC ${SystemCLanguage_VERSION} from ${SystemCLanguage_DIR}")
