#include "server/scene_runtime.h"

#include <algorithm>
#include <limits>

#include "server/sim_types.h"
#include "solver/group_count.h"

namespace hapfem::server {
namespace {

SurfaceFrame EmptyFrame(size_t vertices) {
  SurfaceFrame f;
  f.positions_m.assign(3 * vertices, 0.0f);
  return f;
}

}  // namespace

struct SceneRuntime::Built {
  std::unique_ptr<GroupedSolver> solver;
  GroupCountChoice choice;
};

SceneRuntime::SceneRuntime(io::Scene scene, const ContactSettings& contact, uint32_t mesh_version)
    : SceneRuntime(
          [&] {
            Built b;
            b.solver = io::MakeGroupedSolver(scene, &b.choice);
            return b;
          }(),
          std::move(scene), contact, mesh_version) {}

SceneRuntime::SceneRuntime(Built built, io::Scene&& scene, const ContactSettings& contact,
                           uint32_t mesh_version)
    // The FEM model moves into model_ with the scene; the solver's references to it stay good
    // (the model is held by a unique_ptr, its address unchanged).
    : model_(std::move(scene), built.solver->num_groups(), built.choice, mesh_version),
      solver_(std::move(built.solver)),
      state_(RestState(model_.fem())),
      frames_(EmptyFrame(model_.frames().frame_vertex_count())) {
  ContactSettings settings = contact;
  settings.max_probes = kMaxProbes;
  contact_ = std::make_unique<ProxyContact>(&model_.fem(), solver_.get(), settings);
}

SceneRuntime::~SceneRuntime() = default;

void SceneRuntime::PublishSurface(int64_t tick) {
  SurfaceFrame& f = frames_.write_slot();
  f.tick = tick;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  const FrameLayoutPlan& plan = model_.frames();
  const auto put = [&](size_t v, const Eigen::Vector3f& p) {
    f.positions_m[3 * v] = p.x();
    f.positions_m[3 * v + 1] = p.y();
    f.positions_m[3 * v + 2] = p.z();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (size_t v = 0; v < plan.frame_nodes.size(); ++v)
    put(v, NodeOf(state_.positions_m, plan.frame_nodes[v]).cast<float>());
  for (size_t v = 0; v < plan.stencils.size(); ++v) {  // the VisualVertices layout
    const FrameStencil& st = plan.stencils[v];
    Eigen::Vector3f p = Eigen::Vector3f::Zero();
    for (int k = 0; k < 4; ++k)
      p += st.weights[k] * NodeOf(state_.positions_m, st.nodes[k]).cast<float>();
    put(v, p);
  }
  f.bounds = wire::Bounds({lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()});
  frames_.Publish();
}

}  // namespace hapfem::server
