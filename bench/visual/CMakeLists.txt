# hapfem-visual-bench: a scene's visual surface as the wire and a client see it (docs/MESHING.md,
# "A visual surface"): the binding's distance to the FEM surface, the bytes of a frame, and the
# client's time to rebuild the surface from one.
add_executable(hapfem-visual-bench main.cc)
target_link_libraries(hapfem-visual-bench PRIVATE hapfem_server hapfem_client CLI11::CLI11
                      hapfem_warnings)
