#include "server/scene_model.h"

#include <limits>

#include "server/wire_convert.h"

namespace hapfem::server {

SceneModel::SceneModel(io::Scene scene, int num_groups, const GroupCountChoice& group_choice,
                       uint32_t mesh_version)
    : scene_(std::move(scene)),
      num_groups_(num_groups),
      surface_nodes_(SurfaceNodes(scene_.model->mesh())) {
  const TetMesh& mesh = fem().mesh();
  std::vector<uint32_t> vertex_of_node(mesh.num_nodes(), std::numeric_limits<uint32_t>::max());
  for (size_t v = 0; v < surface_nodes_.size(); ++v) {
    vertex_of_node[surface_nodes_[v]] = static_cast<uint32_t>(v);
    const Vec3& p = mesh.rest_positions()[surface_nodes_[v]];
    for (int k = 0; k < 3; ++k) rest_positions_.push_back(static_cast<float>(p[k]));
  }
  for (const Triangle& t : mesh.surface())
    for (int v : t) triangles_.push_back(vertex_of_node[v]);

  summary_.object_id = 1;
  summary_.mesh_version = mesh_version;
  summary_.vertex_count = static_cast<uint32_t>(surface_nodes_.size());
  summary_.triangle_count = static_cast<uint32_t>(mesh.surface().size());
  summary_.tet_count = static_cast<uint32_t>(mesh.num_tets());
  summary_.rest_bounds = wire::Bounds(ToWire(mesh.bounds_min()), ToWire(mesh.bounds_max()));

  description_ = scene_.config.source + ": " + std::to_string(mesh.num_tets()) + " tets, " +
                 std::to_string(mesh.num_nodes()) + " nodes, " +
                 std::to_string(surface_nodes_.size()) + " surface vertices, " +
                 std::to_string(num_groups) + " groups";
  if (!group_choice.candidates.empty()) {
    description_ +=
        " (" + DescribeGroupCountChoice(group_choice, scene_.config.group_rotation_tolerance_rad) +
        ")";
  }
}

}  // namespace hapfem::server
