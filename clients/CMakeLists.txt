# hapfem_client: what client programs link (issue 8 adds the networking): the device-side
# contact renderer. Uses the protocol library only, never server or solver code.
add_library(hapfem_client STATIC
  contact_renderer.cc
)
target_include_directories(hapfem_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_client PUBLIC hapfem_protocol Eigen3::Eigen PRIVATE hapfem_warnings)
