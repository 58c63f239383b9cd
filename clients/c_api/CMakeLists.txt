# The C API (include/hapfem/hapfem_client.h) as a shared library, libhapfem_client.so, for
# engines that link C (Unity through P/Invoke, Unreal, others). Only the hapfem_* functions are
# exported; the C++ inside (the client library, the protocol, FlatBuffers) stays hidden. Built on
# the portable client library: other programs load it, on any x86-64 (docs/CLIENTS.md).
add_library(hapfem_c SHARED hapfem_client.cc)
# The SONAME follows the header's HAPFEM_ABI_VERSION (read from it: one number, one place).
file(STRINGS include/hapfem/hapfem_client.h HAPFEM_ABI_LINE REGEX "^#define HAPFEM_ABI_VERSION ")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" HAPFEM_ABI_VERSION "${HAPFEM_ABI_LINE}")
set(HAPFEM_ABI_VERSION ${HAPFEM_ABI_VERSION} PARENT_SCOPE)
set_target_properties(hapfem_c PROPERTIES
  OUTPUT_NAME hapfem_client EXPORT_NAME c_api
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${HAPFEM_ABI_VERSION}.${PROJECT_VERSION_MINOR}.${PROJECT_VERSION_PATCH}
  SOVERSION ${HAPFEM_ABI_VERSION})
target_include_directories(hapfem_c PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(hapfem_c PRIVATE ${HAPFEM_PORTABLE_FLAGS})
target_compile_definitions(hapfem_c PRIVATE HAPFEM_VERSION="${PROJECT_VERSION}"
                           HAPFEM_BUILDING_C_API)
target_link_libraries(hapfem_c PRIVATE hapfem_client_portable $<BUILD_INTERFACE:hapfem_warnings>)
target_link_options(hapfem_c PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)

# The example uses the header alone, in C.
add_executable(hapfem-c-example example.c)
set_target_properties(hapfem-c-example PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(hapfem-c-example PRIVATE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${HAPFEM_WERROR}>:-Werror>)
target_link_libraries(hapfem-c-example PRIVATE hapfem_c m)
