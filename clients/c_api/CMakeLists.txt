# The C API (hapfem_client.h) as a shared library, libhapfem_client.so, for engines that link
# C (Unity through P/Invoke, Unreal, others). Only the hapfem_* functions are exported; the
# C++ inside (the client library, the protocol, FlatBuffers) stays hidden.
add_library(hapfem_c SHARED hapfem_client.cc)
set_target_properties(hapfem_c PROPERTIES
  OUTPUT_NAME hapfem_client
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(hapfem_c PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hapfem_c PRIVATE hapfem_client hapfem_warnings)
target_link_options(hapfem_c PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)

# The example uses the header alone, in C.
add_executable(hapfem-c-example example.c)
set_target_properties(hapfem-c-example PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(hapfem-c-example PRIVATE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${HAPFEM_WERROR}>:-Werror>)
target_link_libraries(hapfem-c-example PRIVATE hapfem_c m)
