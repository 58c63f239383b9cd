# hapfem_mesher: closed surfaces (STL, OBJ, PLY) read, checked and filled with tetrahedra by
# Gmsh's API; hapfem-mesh: the command (docs/MESHING.md).
find_package(assimp 5 REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)

add_library(hapfem_mesher STATIC
  assimp_import.cc
  mesh_surface.cc
  regions.cc
  self_intersection.cc
  step_budget.cc
  surface_check.cc
  surface_file.cc
  surface_cache.cc
  surface_mesh.cc
  tet_embedding.cc
  tetrahedralize.cc
  visual_surface.cc
)
target_include_directories(hapfem_mesher SYSTEM PRIVATE ${GMSH_INCLUDE_DIR})
# hapfem_input (not hapfem_io): the scene loader in hapfem_io meshes surfaces with this.
target_link_libraries(hapfem_mesher PUBLIC hapfem_input hapfem_solver
                      PRIVATE assimp::assimp ${GMSH_LIBRARY} PkgConfig::SODIUM hapfem_warnings)

add_executable(hapfem-mesh main.cc)
target_link_libraries(hapfem-mesh PRIVATE hapfem_mesher CLI11::CLI11 hapfem_warnings)
