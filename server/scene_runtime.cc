#include "server/scene_runtime.h"

#include <algorithm>
#include <limits>

#include "server/sim_types.h"
#include "server/wire_convert.h"
#include "solver/group_count.h"

namespace hapfem::server {
namespace {

SurfaceFrame EmptyFrame(size_t vertices) {
  SurfaceFrame f;
  f.positions_m.assign(3 * vertices, 0.0f);
  return f;
}

}  // namespace

SceneRuntime::SceneRuntime(io::Scene scene, const ContactSettings& contact, uint32_t mesh_version)
    : scene_(std::move(scene)),
      state_(RestState(*scene_.model)),
      surface_nodes_(SurfaceNodes(scene_.model->mesh())),
      frames_(EmptyFrame(surface_nodes_.size())) {
  GroupCountChoice choice;
  solver_ = io::MakeGroupedSolver(scene_, &choice);
  ContactSettings settings = contact;
  settings.max_probes = kMaxProbes;
  contact_ = std::make_unique<ProxyContact>(scene_.model.get(), solver_.get(), settings);

  const TetMesh& mesh = model().mesh();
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
                 std::to_string(solver_->num_groups()) + " groups";
  if (!choice.trials.empty()) description_ += " (chosen by timing)";
}

SceneRuntime::~SceneRuntime() = default;

int SceneRuntime::num_groups() const { return solver_->num_groups(); }

void SceneRuntime::PublishSurface(int64_t tick) {
  SurfaceFrame& f = frames_.write_slot();
  f.tick = tick;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (size_t v = 0; v < surface_nodes_.size(); ++v) {
    const Eigen::Vector3f p = NodeOf(state_.positions_m, surface_nodes_[v]).cast<float>();
    f.positions_m[3 * v] = p.x();
    f.positions_m[3 * v + 1] = p.y();
    f.positions_m[3 * v + 2] = p.z();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  f.bounds = wire::Bounds({lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()});
  frames_.Publish();
}

}  // namespace hapfem::server
