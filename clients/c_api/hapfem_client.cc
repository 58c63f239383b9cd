// The C API over hapfem::client::Client (hapfem_client.h). Every entry point catches every
// exception: nothing crosses the C boundary but status codes and the thread's error text.
#include "hapfem/hapfem_client.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "clients/c_api/event_queue.h"
#include "clients/client.h"
#include "clients/contact_renderer.h"
#include "clients/visual_surface.h"

struct hapfem_session {
  explicit hapfem_session(uint32_t mask) : event_mask(mask) {}
  // Declared before the client, so it outlives it: the client's callbacks fill it until the
  // client's destructor has stopped the network thread.
  hapfem::c_api::EventQueue events;
  const uint32_t event_mask;  // hapfem_config.event_mask
  // The HAPFEM_STATE_* the last STATE event said (a session starts connecting); written by the
  // client's callbacks only, under its lock.
  int reported_state = HAPFEM_STATE_CONNECTING;
  std::atomic<bool> grasp{false};  // hapfem_set_grasp: sent with every pose
  // hapfem_get_visual_frame's: the visual surface of the mesh (built at the first call after
  // the mesh came) and the frame it is rebuilt from; one thread at a time.
  std::optional<hapfem::client::VisualSurface> visual;
  std::vector<float> visual_frame;
  std::unique_ptr<hapfem::client::Client> client;
};

struct hapfem_renderer {
  explicit hapfem_renderer(const hapfem::client::RendererSettings& s) : renderer(s) {}
  hapfem::client::ContactRenderer renderer;
};

namespace {

using hapfem::client::ClientSettings;
using hapfem::client::CloseReason;
using hapfem::client::ConnectionEvents;
using hapfem::client::ConnectionState;
namespace wire = hapfem::wire;

thread_local std::string last_error;

int Fail(int code, std::string text) {
  last_error = std::move(text);
  return code;
}

// Runs f, turning any exception into HAPFEM_E_INTERNAL with its text.
template <typename F>
int Guard(F f) {
  try {
    last_error.clear();
    return f();
  } catch (const std::exception& e) {
    return Fail(HAPFEM_E_INTERNAL, e.what());
  } catch (...) {
    return Fail(HAPFEM_E_INTERNAL, "unknown failure");
  }
}

// The status code of a closed session.
int CloseCode(CloseReason reason) {
  switch (reason) {
    case CloseReason::kRejected:
      return HAPFEM_E_REJECTED;
    case CloseReason::kNoAnswer:
      return HAPFEM_E_NO_ANSWER;
    default:
      return HAPFEM_E_CLOSED;
  }
}

// A closed session's code, with its reason as the thread's error text.
int ClosedStatus(const hapfem::client::ClientStatus& s) {
  switch (s.close_reason) {
    case CloseReason::kRejected:
      return Fail(HAPFEM_E_REJECTED, std::string("rejected by the server: ") +
                                         wire::EnumNameRejectReason(s.reject->reason) + " " +
                                         std::string(s.reject->detail.view()));
    case CloseReason::kNoAnswer:
      return Fail(HAPFEM_E_NO_ANSWER, "no answer from the server");
    default:
      return Fail(CloseCode(s.close_reason),
                  std::string("the session ended: ") + hapfem::client::ToString(s.close_reason));
  }
}

int StateOf(ConnectionState s) {
  switch (s) {
    case ConnectionState::kConnected:
      return HAPFEM_STATE_CONNECTED;
    case ConnectionState::kClosed:
      return HAPFEM_STATE_CLOSED;
    default:
      return HAPFEM_STATE_CONNECTING;
  }
}

void FillContactModel(const hapfem::client::ContactSample& sample, hapfem_contact_model* model) {
  const hapfem::protocol::ContactModel& m = sample.model;
  *model = hapfem_contact_model{};
  const auto copy3 = [](const wire::Vec3& v, double* out) {
    out[0] = v.x();
    out[1] = v.y();
    out[2] = v.z();
  };
  copy3(m.force_n, model->force_n);
  copy3(m.torque_n_m, model->torque_n_m);
  for (int i = 0; i < 9; ++i) model->stiffness_n_per_m[i] = m.stiffness_n_per_m.m()->Get(i);
  copy3(m.pose.position_m(), model->pose_position_m);
  const wire::Quat& q = m.pose.orientation();
  model->pose_orientation[0] = q.w();
  model->pose_orientation[1] = q.x();
  model->pose_orientation[2] = q.y();
  model->pose_orientation[3] = q.z();
  model->validity_radius_m = m.validity_radius_m;
  model->received_ns = sample.received_ns;
  model->expires_ns = sample.expires_ns;
  model->pose_sequence = m.pose_sequence;
  static_assert(static_cast<uint32_t>(wire::ContactFlags::Grasping) == HAPFEM_FLAG_GRASPING);
  model->flags = m.flags;
  model->sim_tick = m.sim_tick;
  model->contact_count = static_cast<int>(m.contacts.size());
}

void FillStats(const hapfem::protocol::Stats& in, hapfem_stats* out) {
  *out = hapfem_stats{};
  out->sim_tick = in.sim_tick;
  out->step_ms_median = in.step_ms_median;
  out->step_ms_p99 = in.step_ms_p99;
  out->step_ms_max = in.step_ms_max;
  out->ticks_run = in.ticks_run;
  out->ticks_missed = in.ticks_missed;
  out->resets = in.resets;
  out->sessions = in.sessions;
  out->datagrams_received = in.datagrams_received;
  out->datagrams_sent = in.datagrams_sent;
  out->datagrams_dropped = in.datagrams_dropped;
}

// The events the session's queue takes: the client's callbacks, run on whichever thread holds
// the client's lock (EventQueue), each queuing one event if the mask wants its kind.
ConnectionEvents QueueingEvents(hapfem_session* session) {
  const auto queue = [session](int kind, auto&& fill) {
    if (!(session->event_mask & (1u << kind))) return;
    hapfem_event event{};
    event.kind = kind;
    event.time_ns = hapfem::client::NowNs();
    fill(&event);
    session->events.Push(event);
  };
  ConnectionEvents events;
  events.on_state = [session, queue](ConnectionState state) {
    if (StateOf(state) == session->reported_state) return;  // e.g. Hello sent -> Connect sent
    session->reported_state = StateOf(state);
    queue(HAPFEM_EVENT_STATE, [&](hapfem_event* e) {
      e->state = StateOf(state);
      if (state == ConnectionState::kClosed)
        e->status = CloseCode(session->client->status().close_reason);
    });
  };
  events.on_contact_model = [queue](const hapfem::client::ContactSample& sample) {
    queue(HAPFEM_EVENT_CONTACT_MODEL, [&](hapfem_event* e) {
      FillContactModel(sample, &e->contact_model);
      e->sim_tick = sample.model.sim_tick;
    });
  };
  events.on_frame = [queue](uint32_t frame_id, uint64_t sim_tick, std::span<const float>) {
    queue(HAPFEM_EVENT_FRAME, [&](hapfem_event* e) {
      e->frame_id = frame_id;
      e->sim_tick = sim_tick;
    });
  };
  events.on_stats = [queue](const hapfem::protocol::Stats& stats) {
    queue(HAPFEM_EVENT_STATS, [&](hapfem_event* e) {
      FillStats(stats, &e->stats);
      e->sim_tick = stats.sim_tick;
    });
  };
  events.on_mesh = [queue](const hapfem::client::SurfaceMesh&) {
    queue(HAPFEM_EVENT_MESH, [](hapfem_event*) {});
  };
  events.on_command_result = [queue](const hapfem::protocol::CommandResult& result) {
    queue(HAPFEM_EVENT_COMMAND_RESULT, [&](hapfem_event* e) {
      e->command_id = result.command_id;
      e->status = result.error == wire::ErrorCode::None ? HAPFEM_OK : HAPFEM_E_REJECTED;
    });
  };
  return events;
}

// A session for *config, its client made but not started. Fails with HAPFEM_E_ARGUMENT for a
// bad config, HAPFEM_E_RESOLVE for a host that cannot be resolved.
int MakeSession(const hapfem_config* config, const char* caller,
                std::unique_ptr<hapfem_session>* out) {
  if (config == nullptr || config->host == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, std::string(caller) + ": null config or host");
  if (config->struct_size < sizeof(hapfem_config))
    return Fail(HAPFEM_E_ARGUMENT, std::string(caller) + ": config.struct_size is " +
                                       std::to_string(config->struct_size) + ", this library's " +
                                       "hapfem_config has " +
                                       std::to_string(sizeof(hapfem_config)) +
                                       " bytes (fill it with hapfem_config_default)");
  if (config->role < HAPFEM_ROLE_HAPTIC || config->role > HAPFEM_ROLE_LOAD_TEST)
    return Fail(HAPFEM_E_ARGUMENT, std::string(caller) + ": config.role " +
                                       std::to_string(config->role) + " is none of HAPFEM_ROLE_*");
  ClientSettings s;
  s.host = config->host;
  s.port = config->port;
  s.connection.role = static_cast<wire::Role>(config->role);
  if (config->client_name != nullptr) s.connection.client_name = config->client_name;
  s.connection.device_limits = wire::DeviceLimits(
      static_cast<float>(config->max_force_n), static_cast<float>(config->max_stiffness_n_per_m),
      static_cast<float>(config->max_damping_n_s_per_m));
  const auto want = [&](wire::Stream stream, double hz) {
    if (hz > 0) s.connection.streams.emplace_back(stream, static_cast<float>(hz));
  };
  if (config->role == HAPFEM_ROLE_HAPTIC || config->role == HAPFEM_ROLE_LOAD_TEST)
    want(wire::Stream::ContactModels, 1000.0);
  want(wire::Stream::ProxyStates, config->proxy_states_hz);
  want(wire::Stream::VertexFrames, config->vertex_frames_hz);
  want(wire::Stream::Stats, config->stats_hz);
  s.connection.fetch_mesh = config->fetch_mesh != 0;
  auto session = std::make_unique<hapfem_session>(config->event_mask);
  s.events = QueueingEvents(session.get());
  try {
    session->client = std::make_unique<hapfem::client::Client>(std::move(s));
  } catch (const std::exception& e) {
    return Fail(HAPFEM_E_RESOLVE, e.what());
  }
  *out = std::move(session);
  return HAPFEM_OK;
}

}  // namespace

extern "C" {

uint32_t hapfem_abi_version(void) { return HAPFEM_ABI_VERSION; }

void hapfem_config_default(hapfem_config* config) {
  if (config == nullptr) return;
  *config = hapfem_config{};
  config->struct_size = sizeof(hapfem_config);
  config->host = "127.0.0.1";
  config->port = 47600;
  config->role = HAPFEM_ROLE_HAPTIC;
  config->client_name = "hapfem-c";
  config->max_force_n = 3.3;
  config->max_stiffness_n_per_m = 400.0;
  config->max_damping_n_s_per_m = 2.0;
  config->event_mask = HAPFEM_EVENTS_ALL;
}

int hapfem_open(const hapfem_config* config, int timeout_ms, hapfem_session** session) {
  if (session != nullptr) *session = nullptr;
  if (session == nullptr || timeout_ms < 0)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_open: null session, or a negative timeout");
  return Guard([&] {
    std::unique_ptr<hapfem_session> made;
    if (const int code = MakeSession(config, "hapfem_open", &made); code != HAPFEM_OK) return code;
    if (!made->client->Connect(timeout_ms)) {
      const hapfem::client::ClientStatus status = made->client->status();
      if (status.state != ConnectionState::kClosed)
        return Fail(HAPFEM_E_NO_ANSWER, "no welcome from the server within the timeout");
      return ClosedStatus(status);
    }
    *session = made.release();
    return HAPFEM_OK;
  });
}

int hapfem_connect(const hapfem_config* config, hapfem_session** session) {
  if (session != nullptr) *session = nullptr;
  if (session == nullptr) return Fail(HAPFEM_E_ARGUMENT, "hapfem_connect: null session");
  return Guard([&] {
    std::unique_ptr<hapfem_session> made;
    if (const int code = MakeSession(config, "hapfem_connect", &made); code != HAPFEM_OK)
      return code;
    made->client->Start();
    *session = made.release();
    return HAPFEM_OK;
  });
}

int hapfem_get_state(hapfem_session* session, int* state) {
  if (session == nullptr || state == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_state: null session or state");
  return Guard([&] {
    const hapfem::client::ClientStatus status = session->client->status();
    *state = StateOf(status.state);
    return status.state == ConnectionState::kClosed ? ClosedStatus(status) : HAPFEM_OK;
  });
}

void hapfem_close(hapfem_session* session) {
  Guard([&] {
    // Closed before it is freed: the last events (the state change) are queued while the
    // session is whole.
    if (session != nullptr) session->client->Close();
    delete session;
    return HAPFEM_OK;
  });
}

int hapfem_send_pose(hapfem_session* session, const double position_m[3],
                     const double orientation[4], const double velocity_m_per_s[3],
                     uint32_t* sequence) {
  if (session == nullptr || position_m == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_send_pose: null session or position");
  return Guard([&] {
    hapfem::protocol::ProbePose pose;
    const double identity[4] = {1, 0, 0, 0};
    const double* q = orientation != nullptr ? orientation : identity;
    const auto f = [](double v) { return static_cast<float>(v); };
    pose.pose = wire::Pose(wire::Vec3(f(position_m[0]), f(position_m[1]), f(position_m[2])),
                           wire::Quat(f(q[0]), f(q[1]), f(q[2]), f(q[3])));
    if (velocity_m_per_s != nullptr)
      pose.linear_velocity_m_per_s =
          wire::Vec3(f(velocity_m_per_s[0]), f(velocity_m_per_s[1]), f(velocity_m_per_s[2]));
    pose.grasp = session->grasp.load(std::memory_order_relaxed);
    const uint32_t sent = session->client->SendPose(pose);
    if (sent == 0) return ClosedStatus(session->client->status());
    if (sequence != nullptr) *sequence = sent;
    return HAPFEM_OK;
  });
}

int hapfem_set_grasp(hapfem_session* session, int grasp) {
  if (session == nullptr) return Fail(HAPFEM_E_ARGUMENT, "hapfem_set_grasp: null session");
  session->grasp.store(grasp != 0, std::memory_order_relaxed);
  return HAPFEM_OK;
}

int hapfem_get_contact_model(hapfem_session* session, hapfem_contact_model* model) {
  if (session == nullptr || model == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_contact_model: null session or model");
  return Guard([&] {
    const std::optional<hapfem::client::ContactSample> sample = session->client->contact_model();
    if (!sample) return Fail(HAPFEM_E_NONE_YET, "no contact model yet");
    FillContactModel(*sample, model);
    return HAPFEM_OK;
  });
}

int hapfem_get_status(hapfem_session* session, hapfem_status* status) {
  if (session == nullptr || status == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_status: null session or status");
  return Guard([&] {
    const hapfem::client::ClientStatus s = session->client->status();
    *status = hapfem_status{};
    status->connected = s.state == ConnectionState::kConnected;
    if (s.welcome) {
      status->tick_rate_hz = s.welcome->tick_rate_hz;
      status->vertex_count = s.welcome->object.vertex_count;
      status->triangle_count = s.welcome->object.triangle_count;
    }
    status->rtt_ms = s.smoothed_rtt_ns * 1e-6;
    status->clock_offset_ms = s.clock_offset_ns * 1e-6;
    status->datagrams_sent = s.counters.datagrams_sent;
    status->datagrams_received = s.counters.datagrams_received;
    const auto& contact = s.counters.channels[static_cast<size_t>(wire::Channel::Contact)];
    status->contact_models = contact.received;
    status->contact_models_lost = contact.lost;
    status->frames_completed = s.counters.frames_completed;
    status->events_dropped = session->events.dropped();
    return HAPFEM_OK;
  });
}

int hapfem_get_world(hapfem_session* session, hapfem_world* world) {
  if (session == nullptr || world == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_world: null session or world");
  return Guard([&] {
    const std::optional<hapfem::protocol::Welcome> w = session->client->status().welcome;
    if (!w) return Fail(HAPFEM_E_NONE_YET, "not welcomed yet");
    if (!w->tool || !w->gravity_m_per_s2 || !w->up)
      return Fail(HAPFEM_E_NONE_YET, "the server's welcome names no tool or world (older server)");
    *world = hapfem_world{};
    world->tool_shape =
        w->tool->shape == wire::ToolShape::Capsule ? HAPFEM_TOOL_CAPSULE : HAPFEM_TOOL_SPHERE;
    world->tool_radius_m = w->tool->radius_m;
    world->tool_length_m = w->tool->length_m;
    const wire::Vec3 &g = *w->gravity_m_per_s2, &up = *w->up;
    world->gravity_m_per_s2[0] = g.x();
    world->gravity_m_per_s2[1] = g.y();
    world->gravity_m_per_s2[2] = g.z();
    world->up[0] = up.x();
    world->up[1] = up.y();
    world->up[2] = up.z();
    return HAPFEM_OK;
  });
}

int hapfem_get_stats(hapfem_session* session, hapfem_stats* stats) {
  if (session == nullptr || stats == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_stats: null session or stats");
  return Guard([&] {
    const std::optional<hapfem::protocol::Stats> newest = session->client->stats();
    if (!newest) return Fail(HAPFEM_E_NONE_YET, "no stats yet (was stats_hz set?)");
    FillStats(*newest, stats);
    return HAPFEM_OK;
  });
}

int hapfem_get_mesh(hapfem_session* session, float* positions_m, size_t max_vertices,
                    uint32_t* triangles, size_t max_triangles, size_t* vertex_count,
                    size_t* triangle_count) {
  if (session == nullptr || vertex_count == nullptr || triangle_count == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_mesh: null session or counts");
  return Guard([&] {
    const std::optional<hapfem::client::SurfaceMesh> mesh = session->client->mesh();
    if (!mesh) return Fail(HAPFEM_E_NONE_YET, "no mesh yet (was fetch_mesh set?)");
    *vertex_count = mesh->rest_positions_m.size() / 3;
    *triangle_count = mesh->triangles.size() / 3;
    if (max_vertices < *vertex_count || max_triangles < *triangle_count ||
        (*vertex_count > 0 && positions_m == nullptr) ||
        (*triangle_count > 0 && triangles == nullptr))
      return Fail(HAPFEM_E_TOO_SMALL, "hapfem_get_mesh: the buffers are smaller than the mesh");
    std::copy(mesh->rest_positions_m.begin(), mesh->rest_positions_m.end(), positions_m);
    std::copy(mesh->triangles.begin(), mesh->triangles.end(), triangles);
    return HAPFEM_OK;
  });
}

int hapfem_get_frame(hapfem_session* session, float* positions_m, size_t max_vertices,
                     uint32_t* frame_id) {
  if (session == nullptr || frame_id == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_frame: null session or frame id");
  return Guard([&] {
    size_t floats = 0;
    const std::span<float> buffer(positions_m, positions_m != nullptr ? 3 * max_vertices : 0);
    const std::optional<hapfem::client::FrameStamp> frame =
        session->client->CopyFrame(buffer, &floats);
    if (!frame) return Fail(HAPFEM_E_NONE_YET, "no complete vertex frame yet");
    if (floats > buffer.size())
      return Fail(HAPFEM_E_TOO_SMALL, "hapfem_get_frame: the buffer is smaller than the frame");
    *frame_id = frame->frame_id;
    return HAPFEM_OK;
  });
}

int hapfem_get_visual_mesh(hapfem_session* session, uint32_t* triangles, size_t max_triangles,
                           float* tex_coords, size_t max_vertices, size_t* vertex_count,
                           size_t* triangle_count, int* has_tex_coords) {
  if (session == nullptr || vertex_count == nullptr || triangle_count == nullptr ||
      has_tex_coords == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_visual_mesh: null session or counts");
  return Guard([&] {
    const std::optional<hapfem::client::SurfaceMesh> mesh = session->client->mesh();
    if (!mesh) return Fail(HAPFEM_E_NONE_YET, "no mesh yet (was fetch_mesh set?)");
    std::string error;
    const std::optional<hapfem::client::VisualSurface> visual =
        hapfem::client::VisualSurface::FromMesh(*mesh, &error);
    if (!visual) {
      return Fail(HAPFEM_E_NONE_YET, error.empty()
                                         ? "the scene has no visual surface"
                                         : "the visual surface is inconsistent: " + error);
    }
    *vertex_count = visual->vertex_count();
    *triangle_count = visual->triangles().size() / 3;
    *has_tex_coords = !visual->tex_coords().empty();
    if (max_triangles < *triangle_count || (*triangle_count > 0 && triangles == nullptr) ||
        (*has_tex_coords && (max_vertices < *vertex_count || tex_coords == nullptr)))
      return Fail(HAPFEM_E_TOO_SMALL,
                  "hapfem_get_visual_mesh: the buffers are smaller than the visual surface");
    std::copy(visual->triangles().begin(), visual->triangles().end(), triangles);
    std::copy(visual->tex_coords().begin(), visual->tex_coords().end(), tex_coords);
    return HAPFEM_OK;
  });
}

int hapfem_get_visual_frame(hapfem_session* session, float* positions_m, float* normals,
                            size_t max_vertices, uint32_t* frame_id) {
  if (session == nullptr || frame_id == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_get_visual_frame: null session or frame id");
  return Guard([&] {
    if (!session->visual) {
      const std::optional<hapfem::client::SurfaceMesh> mesh = session->client->mesh();
      if (!mesh) return Fail(HAPFEM_E_NONE_YET, "no mesh yet (was fetch_mesh set?)");
      session->visual = hapfem::client::VisualSurface::FromMesh(*mesh);
      if (!session->visual) return Fail(HAPFEM_E_NONE_YET, "the scene has no visual surface");
      session->visual_frame.assign(mesh->rest_positions_m.size(), 0.0f);
    }
    hapfem::client::VisualSurface& visual = *session->visual;
    if (max_vertices < visual.vertex_count() || positions_m == nullptr || normals == nullptr)
      return Fail(HAPFEM_E_TOO_SMALL,
                  "hapfem_get_visual_frame: the buffers are smaller than the visual surface");
    size_t floats = 0;
    const std::optional<hapfem::client::FrameStamp> frame =
        session->client->CopyFrame(session->visual_frame, &floats);
    if (!frame) return Fail(HAPFEM_E_NONE_YET, "no complete vertex frame yet");
    if (!visual.Update({session->visual_frame.data(), floats})) {
      // Another mesh (a scene reload): built again from it at the next call.
      session->visual.reset();
      return Fail(HAPFEM_E_NONE_YET, "the mesh changed; its visual surface is on its way");
    }
    std::copy(visual.positions_m().begin(), visual.positions_m().end(), positions_m);
    std::copy(visual.normals().begin(), visual.normals().end(), normals);
    *frame_id = frame->frame_id;
    return HAPFEM_OK;
  });
}

int hapfem_next_event(hapfem_session* session, hapfem_event* event) {
  if (session == nullptr || event == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_next_event: null session or event");
  return session->events.Pop(event) ? HAPFEM_OK : HAPFEM_E_NONE_YET;
}

int hapfem_send_command(hapfem_session* session, int kind, const char* argument,
                        uint32_t* command_id) {
  if (session == nullptr || command_id == nullptr || kind < HAPFEM_COMMAND_RESET ||
      kind > HAPFEM_COMMAND_LOAD_SCENE)
    return Fail(HAPFEM_E_ARGUMENT,
                "hapfem_send_command: null session or command id, or an unknown command");
  return Guard([&] {
    const uint32_t id = session->client->SendCommand(static_cast<wire::CommandKind>(kind),
                                                     argument != nullptr ? argument : "");
    if (id == 0) return ClosedStatus(session->client->status());
    *command_id = id;
    return HAPFEM_OK;
  });
}

int hapfem_command(hapfem_session* session, int kind, const char* argument, int timeout_ms) {
  if (session == nullptr || kind < HAPFEM_COMMAND_RESET || kind > HAPFEM_COMMAND_LOAD_SCENE ||
      timeout_ms < 0)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_command: null session or an unknown command");
  return Guard([&] {
    const uint32_t id = session->client->SendCommand(static_cast<wire::CommandKind>(kind),
                                                     argument != nullptr ? argument : "");
    if (id == 0) return ClosedStatus(session->client->status());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      if (const auto result = session->client->command_result(id)) {
        if (result->error == wire::ErrorCode::None) return HAPFEM_OK;
        return Fail(HAPFEM_E_REJECTED, std::string("command refused: ") +
                                           wire::EnumNameErrorCode(result->error) + " " +
                                           std::string(result->detail.view()));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return Fail(HAPFEM_E_NO_ANSWER, "no command result within the timeout");
  });
}

int64_t hapfem_now_ns(void) { return hapfem::client::NowNs(); }

const char* hapfem_last_error(void) { return last_error.c_str(); }

const char* hapfem_version(void) {
  static const std::string version = std::string(HAPFEM_VERSION) + " (protocol " +
                                     std::to_string(hapfem::wire::kProtocolVersion) + ")";
  return version.c_str();
}

hapfem_renderer* hapfem_renderer_create(double max_force_n, double max_stiffness_n_per_m) {
  try {
    hapfem::client::RendererSettings s;
    s.max_force_n = max_force_n;
    s.max_stiffness_n_per_m = max_stiffness_n_per_m;
    return new hapfem_renderer(s);
  } catch (...) {
    last_error = "hapfem_renderer_create: out of memory";
    return nullptr;
  }
}

void hapfem_renderer_destroy(hapfem_renderer* renderer) { delete renderer; }

int hapfem_renderer_set_model(hapfem_renderer* renderer, const hapfem_contact_model* model) {
  if (renderer == nullptr || model == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_renderer_set_model: null renderer or model");
  hapfem::client::LocalContactModel m;
  for (int i = 0; i < 3; ++i) {
    m.x0_m[i] = model->pose_position_m[i];
    m.force_n[i] = model->force_n[i];
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.stiffness_n_per_m(r, c) = model->stiffness_n_per_m[3 * r + c];
  m.validity_radius_m = model->validity_radius_m;
  m.expires_ns = model->expires_ns;
  renderer->renderer.SetModel(m);
  return HAPFEM_OK;
}

int hapfem_renderer_render(hapfem_renderer* renderer, const double x_m[3], int64_t now_ns,
                           double force_n[3]) {
  if (renderer == nullptr || x_m == nullptr || force_n == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_renderer_render: null renderer, position or force");
  const Eigen::Vector3d f =
      renderer->renderer.Render(Eigen::Vector3d(x_m[0], x_m[1], x_m[2]), now_ns);
  for (int i = 0; i < 3; ++i) force_n[i] = f[i];
  return HAPFEM_OK;
}

int hapfem_renderer_set_passivity(hapfem_renderer* renderer, int enabled,
                                  double max_damping_n_s_per_m) {
  if (renderer == nullptr)
    return Fail(HAPFEM_E_ARGUMENT, "hapfem_renderer_set_passivity: null renderer");
  if (!(max_damping_n_s_per_m > 0) || !std::isfinite(max_damping_n_s_per_m))
    return Fail(HAPFEM_E_ARGUMENT,
                "hapfem_renderer_set_passivity: max_damping_n_s_per_m must be > 0, got " +
                    std::to_string(max_damping_n_s_per_m));
  hapfem::client::RendererSettings s = renderer->renderer.settings();
  s.passivity_control = enabled != 0;
  s.max_damping_n_s_per_m = max_damping_n_s_per_m;
  renderer->renderer = hapfem::client::ContactRenderer(s);
  return HAPFEM_OK;
}

double hapfem_renderer_dissipated_energy_j(const hapfem_renderer* renderer) {
  return renderer == nullptr ? 0.0 : renderer->renderer.dissipated_energy_j();
}

// Engine conventions (hapfem_client.h). Each is a relabelling of axes by a reflection M
// (det -1: left-handed to right-handed): v_hapfem = M v_engine, and a rotation by angle t about
// axis a becomes one by -t about M a, so q_hapfem = (w, -M v) for q_engine = (w, v).
void hapfem_vector_from_unity(const double unity[3], double hapfem[3]) {
  const double x = unity[0], y = unity[1], z = unity[2];
  hapfem[0] = x;
  hapfem[1] = z;
  hapfem[2] = y;
}

void hapfem_vector_to_unity(const double hapfem[3], double unity[3]) {
  hapfem_vector_from_unity(hapfem, unity);  // the swap of y and z is its own inverse
}

void hapfem_rotation_from_unity(const double unity_xyzw[4], double hapfem_wxyz[4]) {
  const double x = unity_xyzw[0], y = unity_xyzw[1], z = unity_xyzw[2], w = unity_xyzw[3];
  hapfem_wxyz[0] = w;
  hapfem_wxyz[1] = -x;
  hapfem_wxyz[2] = -z;
  hapfem_wxyz[3] = -y;
}

void hapfem_rotation_to_unity(const double hapfem_wxyz[4], double unity_xyzw[4]) {
  const double w = hapfem_wxyz[0], x = hapfem_wxyz[1], y = hapfem_wxyz[2], z = hapfem_wxyz[3];
  unity_xyzw[0] = -x;
  unity_xyzw[1] = -z;
  unity_xyzw[2] = -y;
  unity_xyzw[3] = w;
}

namespace {
constexpr double kMetresPerCentimetre = 0.01;
}  // namespace

void hapfem_direction_from_unreal(const double unreal[3], double hapfem[3]) {
  const double x = unreal[0], y = unreal[1], z = unreal[2];
  hapfem[0] = x;
  hapfem[1] = -y;
  hapfem[2] = z;
}

void hapfem_direction_to_unreal(const double hapfem[3], double unreal[3]) {
  hapfem_direction_from_unreal(hapfem, unreal);  // the flip of y is its own inverse
}

void hapfem_position_from_unreal(const double unreal_cm[3], double hapfem_m[3]) {
  hapfem_direction_from_unreal(unreal_cm, hapfem_m);
  for (int i = 0; i < 3; ++i) hapfem_m[i] *= kMetresPerCentimetre;
}

void hapfem_position_to_unreal(const double hapfem_m[3], double unreal_cm[3]) {
  hapfem_direction_to_unreal(hapfem_m, unreal_cm);
  for (int i = 0; i < 3; ++i) unreal_cm[i] /= kMetresPerCentimetre;
}

void hapfem_rotation_from_unreal(const double unreal_xyzw[4], double hapfem_wxyz[4]) {
  const double x = unreal_xyzw[0], y = unreal_xyzw[1], z = unreal_xyzw[2], w = unreal_xyzw[3];
  hapfem_wxyz[0] = w;
  hapfem_wxyz[1] = -x;
  hapfem_wxyz[2] = y;
  hapfem_wxyz[3] = -z;
}

void hapfem_rotation_to_unreal(const double hapfem_wxyz[4], double unreal_xyzw[4]) {
  const double w = hapfem_wxyz[0], x = hapfem_wxyz[1], y = hapfem_wxyz[2], z = hapfem_wxyz[3];
  unreal_xyzw[0] = -x;
  unreal_xyzw[1] = y;
  unreal_xyzw[2] = -z;
  unreal_xyzw[3] = w;
}

}  // extern "C"
