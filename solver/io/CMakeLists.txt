# hapfem_io: everything that reads or writes files for the solver (mesh files, VTK output,
# scene config). Kept out of hapfem_solver so the core never parses.
# hapfem_input: the error type and the checked file read every reader shares (hapfem_mesher too).
add_library(hapfem_input STATIC input_error.cc)
target_include_directories(hapfem_input PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_input PRIVATE hapfem_warnings)

add_library(hapfem_io STATIC
  config_table.cc
  gmsh_reader.cc
  mesh_file.cc
  scene.cc
  tetgen_reader.cc
  text_reader.cc
  vtu_writer.cc
)
target_link_libraries(hapfem_io PUBLIC hapfem_solver hapfem_input hapfem_mesher
                      tomlplusplus::tomlplusplus PRIVATE hapfem_warnings)
