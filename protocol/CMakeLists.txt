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

add_library(hapfem_protocol STATIC
  chunking.cc
  control_channel.cc
  clock_sync.cc
  codec.cc
  datagram_gate.cc
  sealing.cc
)
add_dependencies(hapfem_protocol hapfem_protocol_generated)
# Position-independent: the client library's C API is a shared library.
set_target_properties(hapfem_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(hapfem_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(hapfem_protocol SYSTEM PUBLIC ${HAPFEM_GENERATED})
target_link_libraries(hapfem_protocol PUBLIC flatbuffers::flatbuffers PkgConfig::SODIUM
                      PRIVATE hapfem_warnings)
