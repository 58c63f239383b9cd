#include "server/scene_model.h"

#include "server/wire_convert.h"

namespace hapfem::server {

SceneModel::SceneModel(io::Scene scene, int num_groups, const GroupCountChoice& group_choice,
                       uint32_t mesh_version)
    : scene_(std::move(scene)),
      num_groups_(num_groups),
      frames_(PlanFrames(scene_.model->mesh(), scene_.visual)) {
  const TetMesh& mesh = fem().mesh();
  summary_.object_id = 1;
  summary_.mesh_version = mesh_version;
  summary_.vertex_count = static_cast<uint32_t>(frames_.frame_vertex_count());
  summary_.triangle_count = static_cast<uint32_t>(frames_.triangles.size() / 3);
  summary_.tet_count = static_cast<uint32_t>(mesh.num_tets());
  summary_.rest_bounds = wire::Bounds(ToWire(mesh.bounds_min()), ToWire(mesh.bounds_max()));
  summary_.frame_layout = frames_.layout;
  summary_.visual_vertex_count = frames_.visual_vertex_count();
  summary_.visual_triangle_count = frames_.visual_triangle_count();
  summary_.visual_tex_coords = !frames_.visual_tex_coords.empty();

  description_ = scene_.config.source + ": " + std::to_string(mesh.num_tets()) + " tets, " +
                 std::to_string(mesh.num_nodes()) + " nodes, " +
                 std::to_string(SurfaceNodes(mesh).size()) + " surface vertices, " +
                 std::to_string(num_groups) + " groups";
  if (frames_.layout != wire::FrameLayout::Surface) {
    description_ += ", a visual surface of " + std::to_string(frames_.visual_vertex_count()) +
                    " vertices, frames of " + std::to_string(frames_.frame_vertex_count()) +
                    (frames_.layout == wire::FrameLayout::BoundNodes
                         ? " (the FEM surface and the nodes it is bound to)"
                         : " (the visual vertices)");
  }
  if (!group_choice.candidates.empty()) {
    description_ +=
        " (" + DescribeGroupCountChoice(group_choice, scene_.config.group_rotation_tolerance_rad) +
        ")";
  }
}

}  // namespace hapfem::server
