# hapfem_protocol: the wire protocol (docs/PROTOCOL.md). The FlatBuffers schema is compiled by
# flatc at build time: C++ for the library, Python for clients (into build/.../python, run with
# Debian's python3-flatbuffers). Depends on neither the solver nor the server.
find_package(FlatBuffers 2 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
# libsodium: the sealed mode's AEAD and key exchange here, the cookies' MACs in the server.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium)

set(HAPFEM_SCHEMA ${CMAKE_CURRENT_SOURCE_DIR}/hapfem.fbs)
set(HAPFEM_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(HAPFEM_PYTHON_OUT ${CMAKE_CURRENT_BINARY_DIR}/python)
add_custom_command(
  OUTPUT ${HAPFEM_GENERATED}/protocol/hapfem_generated.h
  COMMAND flatbuffers::flatc --cpp --scoped-enums -o ${HAPFEM_GENERATED}/protocol ${HAPFEM_SCHEMA}
  DEPENDS ${HAPFEM_SCHEMA}
  COMMENT "flatc: C++ code for protocol/hapfem.fbs")
add_custom_command(
  OUTPUT ${HAPFEM_PYTHON_OUT}/hapfem/wire/Datagram.py
  COMMAND flatbuffers::flatc --python -o ${HAPFEM_PYTHON_OUT} ${HAPFEM_SCHEMA}
  DEPENDS ${HAPFEM_SCHEMA}
  COMMENT "flatc: Python code for protocol/hapfem.fbs")
add_custom_target(hapfem_protocol_generated DEPENDS ${HAPFEM_GENERATED}/protocol/hapfem_generated.h
                                                   ${HAPFEM_PYTHON_OUT}/hapfem/wire/Datagram.py)
set(HAPFEM_PROTOCOL_PYTHON_DIR ${HAPFEM_PYTHON_OUT} CACHE INTERNAL "generated Python package")

# Built twice from the same sources: hapfem_protocol for the daemon and the in-tree programs
# (tuned like them), hapfem_protocol_portable for what other programs link (baseline x86-64,
# exported as hapfem::protocol; see HAPFEM_PORTABLE_FLAGS in the top-level CMakeLists.txt).
function(hapfem_add_protocol_library name)
  add_library(${name} STATIC
    chunking.cc
    control_channel.cc
    clock_sync.cc
    codec.cc
    datagram_gate.cc
    sealing.cc
  )
  add_dependencies(${name} hapfem_protocol_generated)
  # Position-independent: the client library's C API is a shared library.
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${HAPFEM_INSTALL_INCLUDEDIR}>)
  target_include_directories(${name} SYSTEM PUBLIC $<BUILD_INTERFACE:${HAPFEM_GENERATED}>)
  target_link_libraries(${name} PUBLIC flatbuffers::flatbuffers PkgConfig::SODIUM
                        PRIVATE $<BUILD_INTERFACE:hapfem_warnings>)
endfunction()
hapfem_add_protocol_library(hapfem_protocol)
if(NOT HAPFEM_FUZZ)
  hapfem_add_protocol_library(hapfem_protocol_portable)
  target_compile_options(hapfem_protocol_portable PRIVATE ${HAPFEM_PORTABLE_FLAGS})
  set_target_properties(hapfem_protocol_portable PROPERTIES EXPORT_NAME protocol
                        OUTPUT_NAME hapfem_protocol ARCHIVE_OUTPUT_DIRECTORY portable)
endif()
