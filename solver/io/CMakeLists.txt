# hapfem_io: everything that reads or writes files for the solver (mesh files, VTK output,
# scene config). Kept out of hapfem_solver so the core never parses.
add_library(hapfem_io STATIC
  config_table.cc
  gmsh_reader.cc
  input_error.cc
  mesh_file.cc
  scene.cc
  tetgen_reader.cc
  text_reader.cc
  vtu_writer.cc
)
target_link_libraries(hapfem_io PUBLIC hapfem_solver tomlplusplus::tomlplusplus PRIVATE hapfem_warnings)
