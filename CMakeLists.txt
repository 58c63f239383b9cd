cmake_minimum_required(VERSION 3.25)
project(hapfem VERSION 0.1.0 LANGUAGES C CXX)

# Real-time soft-body simulation server for haptics and VR. See README.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HAPFEM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HAPFEM_BUILD_BENCH "Build the benchmarks (bench/) and their smoke tests" ON)
option(HAPFEM_WERROR "Treat warnings in project code as errors" ON)
set(HAPFEM_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address,undefined' or 'thread'")
option(HAPFEM_FUZZ "Build only the libFuzzer targets (tests/fuzz; clang) and what they test" OFF)

# Warnings for project code only; third-party headers come in as SYSTEM.
add_library(hapfem_warnings INTERFACE)
target_compile_options(hapfem_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  $<$<BOOL:${HAPFEM_WERROR}>:-Werror>
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation at -O2+
  # (GCC bug 105329); the warning is off for GCC until the fixed compiler ships in Debian.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# The solver's dense kernels (Eigen) run about 25% faster with AVX2 + FMA (docs/PERFORMANCE.md).
# AUTO turns them on when the compiler takes -march=x86-64-v3 and the build machine has them:
# the daemon is built where it runs. OFF builds for any x86-64.
set(HAPFEM_X86_64_V3 AUTO CACHE STRING "Build for x86-64-v3 (AVX2, FMA): AUTO, ON or OFF")
if(HAPFEM_X86_64_V3 STREQUAL "AUTO")
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=x86-64-v3 HAPFEM_COMPILER_HAS_V3)
  set(HAPFEM_HOST_HAS_V3 OFF)
  if(EXISTS /proc/cpuinfo)
    file(STRINGS /proc/cpuinfo HAPFEM_CPU_FLAGS REGEX "^flags" LIMIT_COUNT 1)
    if(HAPFEM_CPU_FLAGS MATCHES " avx2( |$)" AND HAPFEM_CPU_FLAGS MATCHES " fma( |$)"
       AND HAPFEM_CPU_FLAGS MATCHES " bmi2( |$)" AND HAPFEM_CPU_FLAGS MATCHES " movbe( |$)")
      set(HAPFEM_HOST_HAS_V3 ON)
    endif()
  endif()
  if(HAPFEM_COMPILER_HAS_V3 AND HAPFEM_HOST_HAS_V3)
    set(HAPFEM_USE_V3 ON)
  else()
    set(HAPFEM_USE_V3 OFF)
  endif()
else()
  set(HAPFEM_USE_V3 ${HAPFEM_X86_64_V3})
endif()
message(STATUS "hapfem: x86-64-v3 (AVX2, FMA) code: ${HAPFEM_USE_V3}")
if(HAPFEM_USE_V3)
  add_compile_options(-march=x86-64-v3)
endif()
# What other programs link or load (the C API's shared library, the exported client and
# protocol libraries) runs on any x86-64: those targets add these after the flags above, and the
# last -march wins. tests/packaging checks the shared library for AVX instructions.
set(HAPFEM_PORTABLE_FLAGS -march=x86-64 -mtune=generic)

include(GNUInstallDirs)
# The client library's C++ headers install as include/hapfem/{clients,protocol}/*.h; they
# include each other as "clients/..." and "protocol/...".
set(HAPFEM_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/hapfem)

if(HAPFEM_SANITIZE)
  add_compile_options(-fsanitize=${HAPFEM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HAPFEM_SANITIZE})
endif()
if(HAPFEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HAPFEM_FUZZ needs clang (libFuzzer): configure with CMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for the fuzzers in every library they link; the targets link libFuzzer itself.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
# Standalone Asio (header-only): the daemon's network thread and the client library's socket.
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(hapfem_asio INTERFACE)
target_include_directories(hapfem_asio SYSTEM INTERFACE ${ASIO_INCLUDE_DIR})
target_compile_definitions(hapfem_asio INTERFACE ASIO_STANDALONE ASIO_NO_DEPRECATED)

add_subdirectory(protocol)
if(HAPFEM_FUZZ)
  # The fuzz build: the libraries the targets test, and the targets (scripts/fuzz.sh).
  add_subdirectory(mesher)
  add_subdirectory(server)
  add_subdirectory(solver)
  add_subdirectory(solver/io)
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(clients)
add_subdirectory(clients/c_api)
add_subdirectory(clients/load)
add_subdirectory(clients/device)
add_subdirectory(clients/device_plugins)
add_subdirectory(clients/view)
add_subdirectory(mesher)
add_subdirectory(server)
add_subdirectory(solver)
add_subdirectory(solver/experiments)
add_subdirectory(solver/io)
add_subdirectory(solver/demo)
if(HAPFEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/install.cmake)
include(cmake/packaging.cmake)
include(CPack)

if(HAPFEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
