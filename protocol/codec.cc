#include "protocol/codec.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <type_traits>

#include "protocol/chunking.h"

namespace hapfem::protocol {
namespace {

namespace w = wire;

// ------------------------------------------------------------------ value checks

bool Finite(float v) { return std::isfinite(v); }
bool Finite(const w::Vec3& v) { return Finite(v.x()) && Finite(v.y()) && Finite(v.z()); }
bool Finite(const w::Mat3& m) {
  for (float v : *m.m())
    if (!Finite(v)) return false;
  return true;
}
// A squared norm of (within kUnitLengthTolerance) one.
bool UnitLength(float norm2) {
  return std::isfinite(norm2) && std::abs(std::sqrt(norm2) - 1.0f) <= kUnitLengthTolerance;
}
bool UnitQuaternion(const w::Quat& q) {
  return UnitLength(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
}
bool UnitVector(const w::Vec3& v) {
  return UnitLength(v.x() * v.x() + v.y() * v.y() + v.z() * v.z());
}
bool Valid(const w::Pose& p) { return Finite(p.position_m()) && UnitQuaternion(p.orientation()); }
// Finite, and every component within +-limit.
bool Within(const w::Vec3& v, float limit) {
  return Finite(v) && std::abs(v.x()) <= limit && std::abs(v.y()) <= limit &&
         std::abs(v.z()) <= limit;
}
bool Valid(const w::Bounds& b) {
  return Finite(b.min_m()) && Finite(b.max_m()) && b.min_m().x() <= b.max_m().x() &&
         b.min_m().y() <= b.max_m().y() && b.min_m().z() <= b.max_m().z();
}
bool Valid(const w::DeviceLimits& l) {
  return Finite(l.max_force_n()) && l.max_force_n() >= 0 && Finite(l.max_stiffness_n_per_m()) &&
         l.max_stiffness_n_per_m() >= 0 && Finite(l.max_damping_n_s_per_m()) &&
         l.max_damping_n_s_per_m() >= 0;
}
template <typename E>
bool InRange(E e) {
  using U = std::underlying_type_t<E>;
  return static_cast<U>(e) <= static_cast<U>(E::MAX);
}
bool Valid(const w::StreamRate& s) {
  return InRange(s.stream()) && Finite(s.rate_hz()) && s.rate_hz() >= 0;
}
bool Valid(const w::Contact& c) {
  return Finite(c.point_m()) && Finite(c.normal()) && Finite(c.gap_m()) &&
         Finite(c.compliance_m_per_n());
}

// Reads a table's struct field; absent fields read as the default struct.
template <typename S>
S Or(const S* s) {
  return s ? *s : S();
}

// Copies of a table's variable parts into their bounded forms; false if they do not fit (or,
// for structs, hold a bad value). Absent reads as empty.
template <typename T, size_t N>
bool ReadVector(const flatbuffers::Vector<T>* v, BoundedVector<T, N>* out) {
  if (!v) {
    out->Clear();
    return true;
  }
  return out->Assign({v->data(), v->size()});
}
template <typename S, size_t N>
bool ReadStructs(const flatbuffers::Vector<const S*>* v, BoundedVector<S, N>* out) {
  out->Clear();
  if (!v) return true;
  if (v->size() > N) return false;
  for (const S* s : *v) {
    if (!Valid(*s)) return false;
    out->PushBack(*s);
  }
  return true;
}
template <size_t N>
bool ReadString(const flatbuffers::String* s, BoundedString<N>* out) {
  return out->Assign(s ? s->string_view() : std::string_view());
}
bool ReadCookie(const flatbuffers::Vector<uint8_t>* v, BoundedVector<uint8_t, kCookieBytes>* out) {
  return v && v->size() == kCookieBytes && ReadVector(v, out);
}
// Absent (plain mode) or exactly a key.
bool ReadPublicKey(const flatbuffers::Vector<uint8_t>* v,
                   BoundedVector<uint8_t, kPublicKeyBytes>* out) {
  return (!v || v->size() == kPublicKeyBytes) && ReadVector(v, out);
}

// Decoding of one table into its plain struct (freshly default-constructed): returns the bad
// field, or null.
const char* Read(const w::Hello& in, Hello* out) {
  out->role = in.role();
  if (!InRange(in.role())) return "hello.role";
  if (!ReadString(in.client_name(), &out->client_name)) return "hello.client_name";
  out->device_limits = Or(in.device_limits());
  if (!Valid(out->device_limits)) return "hello.device_limits";
  if (!ReadStructs(in.streams(), &out->streams)) return "hello.streams";
  out->padding_bytes = in.padding() ? in.padding()->size() : 0;
  if (out->padding_bytes > kMaxHelloPadding) return "hello.padding";
  out->sent_unix_ms = in.sent_unix_ms();
  return nullptr;
}
const char* Read(const w::Challenge& in, Challenge* out) {
  if (!ReadCookie(in.cookie(), &out->cookie)) return "challenge.cookie";
  out->cookie_lifetime_ms = in.cookie_lifetime_ms();
  return nullptr;
}
const char* Read(const w::Connect& in, Connect* out) {
  if (!ReadCookie(in.cookie(), &out->cookie)) return "connect.cookie";
  if (!ReadPublicKey(in.public_key(), &out->public_key)) return "connect.public_key";
  if (!in.hello()) return "connect.hello";
  return Read(*in.hello(), &out->hello);
}
const char* Read(const w::Welcome& in, Welcome* out) {
  out->session_id = in.session_id();
  if (out->session_id == 0) return "welcome.session_id";
  out->tick_rate_hz = in.tick_rate_hz();
  if (!Finite(out->tick_rate_hz) || out->tick_rate_hz <= 0) return "welcome.tick_rate_hz";
  if (!ReadStructs(in.granted(), &out->granted)) return "welcome.granted";
  out->object = {};
  if (const w::ObjectSummary* o = in.object()) {
    out->object = {o->object_id(),        o->mesh_version(),        o->vertex_count(),
                   o->triangle_count(),   o->tet_count(),           Or(o->rest_bounds()),
                   o->frame_layout(),     o->visual_vertex_count(), o->visual_triangle_count(),
                   o->visual_tex_coords()};
    if (!Valid(out->object.rest_bounds)) return "welcome.object.rest_bounds";
    if (!InRange(o->frame_layout())) return "welcome.object.frame_layout";
    if ((o->frame_layout() == w::FrameLayout::Surface) != (o->visual_vertex_count() == 0))
      return "welcome.object.visual_vertex_count";
  }
  out->ping_interval_ms = in.ping_interval_ms();
  out->warn_after_ms = in.warn_after_ms();
  out->drop_after_ms = in.drop_after_ms();
  if (!ReadString(in.server_name(), &out->server_name)) return "welcome.server_name";
  if (!ReadPublicKey(in.public_key(), &out->public_key)) return "welcome.public_key";
  out->tool.reset();
  if (const w::ToolGeometry* t = in.tool()) {
    out->tool = ToolGeometry{t->shape(), t->radius_m(), t->length_m()};
    if (!InRange(t->shape())) return "welcome.tool.shape";
    if (!Finite(t->radius_m()) || t->radius_m() <= 0) return "welcome.tool.radius_m";
    if (!Finite(t->length_m()) || t->length_m() < 0) return "welcome.tool.length_m";
  }
  out->gravity_m_per_s2.reset();
  if (const w::Vec3* g = in.gravity_m_per_s2()) {
    if (!Finite(*g)) return "welcome.gravity_m_per_s2";
    out->gravity_m_per_s2 = *g;
  }
  out->up.reset();
  if (const w::Vec3* u = in.up()) {
    if (!UnitVector(*u)) return "welcome.up";
    out->up = *u;
  }
  return nullptr;
}
const char* Read(const w::Reject& in, Reject* out) {
  out->reason = in.reason();
  if (!InRange(in.reason())) return "reject.reason";
  if (!ReadString(in.detail(), &out->detail)) return "reject.detail";
  out->min_version = in.min_version();
  out->max_version = in.max_version();
  return nullptr;
}
const char* Read(const w::Subscribe& in, Subscribe* out) {
  return ReadStructs(in.streams(), &out->streams) ? nullptr : "subscribe.streams";
}
const char* Read(const w::MeshRequest& in, MeshRequest* out) {
  out->object_id = in.object_id();
  out->part = in.part();
  return InRange(in.part()) ? nullptr : "mesh_request.part";
}
const char* Read(const w::MeshChunk& in, MeshChunk* out) {
  out->object_id = in.object_id();
  out->mesh_version = in.mesh_version();
  out->part = in.part();
  if (!InRange(in.part())) return "mesh_chunk.part";
  out->total_count = in.total_count();
  out->first_index = in.first_index();
  out->count = in.count();
  out->chunk_index = in.chunk_index();
  out->chunk_count = in.chunk_count();
  if (out->chunk_index >= out->chunk_count) return "mesh_chunk.chunk_index";
  if (uint64_t{out->first_index} + out->count > out->total_count) return "mesh_chunk.count";
  // Each array as the part's shape says (absent where it says none), finite floats.
  const MeshPartShape shape = ShapeOf(out->part);
  if (!ReadVector(in.positions_m(), &out->positions_m) ||
      out->positions_m.size() != size_t{shape.positions} * out->count)
    return "mesh_chunk.positions_m";
  if (!ReadVector(in.indices(), &out->indices) ||
      out->indices.size() != size_t{shape.indices} * out->count)
    return "mesh_chunk.indices";
  if (!ReadVector(in.values(), &out->values) ||
      out->values.size() != size_t{shape.values} * out->count)
    return "mesh_chunk.values";
  for (float v : out->positions_m)
    if (!Finite(v)) return "mesh_chunk.positions_m";
  for (float v : out->values)
    if (!Finite(v)) return "mesh_chunk.values";
  return nullptr;
}
const char* Read(const w::MissingChunks& in, MissingChunks* out) {
  out->object_id = in.object_id();
  out->mesh_version = in.mesh_version();
  out->part = in.part();
  if (!InRange(in.part())) return "missing_chunks.part";
  return ReadVector(in.chunk_indices(), &out->chunk_indices) ? nullptr
                                                             : "missing_chunks.chunk_indices";
}
const char* Read(const w::ProbePose& in, ProbePose* out) {
  out->probe_id = in.probe_id();
  if (!in.pose() || !Valid(*in.pose()) || !Within(in.pose()->position_m(), kMaxProbePositionM))
    return "probe_pose.pose";
  out->pose = *in.pose();
  out->linear_velocity_m_per_s = Or(in.linear_velocity_m_per_s());
  if (!Within(out->linear_velocity_m_per_s, kMaxProbeSpeedMPerS))
    return "probe_pose.linear_velocity_m_per_s";
  out->angular_velocity_rad_per_s = Or(in.angular_velocity_rad_per_s());
  if (!Within(out->angular_velocity_rad_per_s, kMaxProbeAngularSpeedRadPerS))
    return "probe_pose.angular_velocity_rad_per_s";
  out->buttons = static_cast<uint32_t>(in.buttons());
  out->grasp = in.grasp();
  return nullptr;
}
const char* Read(const w::ContactModel& in, ContactModel* out) {
  out->probe_id = in.probe_id();
  out->pose_sequence = in.pose_sequence();
  if (!in.pose() || !Valid(*in.pose())) return "contact_model.pose";
  out->pose = *in.pose();
  out->force_n = Or(in.force_n());
  if (!Finite(out->force_n)) return "contact_model.force_n";
  out->torque_n_m = Or(in.torque_n_m());
  if (!Finite(out->torque_n_m)) return "contact_model.torque_n_m";
  out->stiffness_n_per_m = Or(in.stiffness_n_per_m());
  if (!Finite(out->stiffness_n_per_m)) return "contact_model.stiffness_n_per_m";
  if (!ReadStructs(in.contacts(), &out->contacts)) return "contact_model.contacts";
  out->validity_radius_m = in.validity_radius_m();
  if (!Finite(out->validity_radius_m) || out->validity_radius_m < 0)
    return "contact_model.validity_radius_m";
  out->valid_for_ns = in.valid_for_ns();
  out->flags = static_cast<uint32_t>(in.flags());
  out->sim_tick = in.sim_tick();
  return nullptr;
}
const char* Read(const w::ProxyState& in, ProxyState* out) {
  out->probe_id = in.probe_id();
  if (!in.pose() || !Valid(*in.pose())) return "proxy_state.pose";
  out->pose = *in.pose();
  out->linear_velocity_m_per_s = Or(in.linear_velocity_m_per_s());
  if (!Finite(out->linear_velocity_m_per_s)) return "proxy_state.linear_velocity_m_per_s";
  out->in_contact = in.in_contact();
  out->sim_tick = in.sim_tick();
  return nullptr;
}
const char* Read(const w::VertexFrameChunk& in, VertexFrameChunk* out) {
  out->object_id = in.object_id();
  out->mesh_version = in.mesh_version();
  out->frame_id = in.frame_id();
  out->sim_tick = in.sim_tick();
  out->first_vertex = in.first_vertex();
  out->count = in.count();
  out->chunk_index = in.chunk_index();
  out->chunk_count = in.chunk_count();
  if (out->chunk_index >= out->chunk_count) return "vertex_frame_chunk.chunk_index";
  out->encoding = in.encoding();
  if (!InRange(in.encoding())) return "vertex_frame_chunk.encoding";
  out->bounds = Or(in.bounds());
  if (out->encoding == w::VertexEncoding::Float32) {
    if (!ReadVector(in.positions_m(), &out->positions_m) ||
        out->positions_m.size() != 3u * out->count || in.quantized())
      return "vertex_frame_chunk.positions_m";
    for (float v : out->positions_m)
      if (!Finite(v)) return "vertex_frame_chunk.positions_m";
  } else {
    if (!Valid(out->bounds)) return "vertex_frame_chunk.bounds";
    if (!ReadVector(in.quantized(), &out->quantized) || out->quantized.size() != 3u * out->count ||
        in.positions_m())
      return "vertex_frame_chunk.quantized";
  }
  return nullptr;
}
const char* Read(const w::Stats& in, Stats* out) {
  *out = {in.sim_tick(),          in.step_ms_median(),     in.step_ms_p99(),
          in.step_ms_max(),       in.ticks_missed(),       in.resets(),
          in.sessions(),          in.datagrams_received(), in.datagrams_sent(),
          in.datagrams_dropped(), in.ticks_run(),          in.rotation_spread_rad()};
  if (!(Finite(out->step_ms_median) && Finite(out->step_ms_p99) && Finite(out->step_ms_max)))
    return "stats.step_ms";
  return Finite(out->rotation_spread_rad) ? nullptr : "stats.rotation_spread_rad";
}
const char* Read(const w::Command& in, Command* out) {
  out->command_id = in.command_id();
  out->kind = in.kind();
  if (!InRange(in.kind())) return "command.kind";
  return ReadString(in.argument(), &out->argument) ? nullptr : "command.argument";
}
const char* Read(const w::CommandResult& in, CommandResult* out) {
  out->command_id = in.command_id();
  out->error = in.error();
  if (!InRange(in.error())) return "command_result.error";
  return ReadString(in.detail(), &out->detail) ? nullptr : "command_result.detail";
}
const char* Read(const w::Ping&, Ping*) { return nullptr; }
const char* Read(const w::Pong& in, Pong* out) {
  out->ping_sequence = in.ping_sequence();
  return nullptr;
}
const char* Read(const w::Goodbye& in, Goodbye* out) {
  out->reason = in.reason();
  return InRange(in.reason()) ? nullptr : "goodbye.reason";
}
const char* Read(const w::Error& in, Error* out) {
  out->code = in.code();
  if (!InRange(in.code())) return "error.code";
  if (!ReadString(in.detail(), &out->detail)) return "error.detail";
  out->offending_channel = in.offending_channel();
  if (!InRange(in.offending_channel())) return "error.offending_channel";
  out->offending_sequence = in.offending_sequence();
  return nullptr;
}

// The schema's union members, in the order of protocol::Message's alternatives.
using Tables = std::tuple<w::Hello, w::Challenge, w::Connect, w::Welcome, w::Reject, w::Subscribe,
                          w::MeshRequest, w::MeshChunk, w::MissingChunks, w::ProbePose,
                          w::ContactModel, w::ProxyState, w::VertexFrameChunk, w::Stats, w::Command,
                          w::CommandResult, w::Ping, w::Pong, w::Goodbye, w::Error>;
static_assert(std::tuple_size_v<Tables> == std::variant_size_v<Message>);
static_assert(std::tuple_size_v<Tables> == static_cast<size_t>(w::Message::MAX));

template <size_t I>
using TableOf = std::tuple_element_t<I, Tables>;

// Reads the union member into the alternative of the same index.
template <size_t I = 0>
const char* ReadMessage(const w::Datagram& in, Message* out) {
  if constexpr (I == std::variant_size_v<Message>) {
    return "message";  // unreachable: the gate rejected unknown types
  } else {
    static_assert(static_cast<size_t>(w::MessageTraits<TableOf<I>>::enum_value) == I + 1);
    if (static_cast<size_t>(in.message_type()) != I + 1) return ReadMessage<I + 1>(in, out);
    return Read(*in.message_as<TableOf<I>>(), &out->emplace<I>());
  }
}

// ------------------------------------------------------------------ encoding

using Builder = flatbuffers::FlatBufferBuilder;

template <size_t N>
flatbuffers::Offset<flatbuffers::String> Text(Builder& b, const BoundedString<N>& s) {
  return b.CreateString(s.view().data(), s.view().size());
}
template <typename T, size_t N>
flatbuffers::Offset<flatbuffers::Vector<T>> Items(Builder& b, const BoundedVector<T, N>& v) {
  return b.CreateVector(v.data(), v.size());
}
template <typename S, size_t N>
flatbuffers::Offset<flatbuffers::Vector<const S*>> StructItems(Builder& b,
                                                               const BoundedVector<S, N>& v) {
  return b.CreateVectorOfStructs(v.data(), v.size());
}
// Optional arrays are left out when empty, so that "absent" and "empty" read the same.
template <typename T, size_t N>
flatbuffers::Offset<flatbuffers::Vector<T>> ItemsIfAny(Builder& b, const BoundedVector<T, N>& v) {
  return v.empty() ? 0 : Items(b, v);
}

flatbuffers::Offset<w::Hello> Write(Builder& b, const Hello& m) {
  const auto name = Text(b, m.client_name);
  const auto streams = StructItems(b, m.streams);
  flatbuffers::Offset<flatbuffers::Vector<uint8_t>> padding = 0;
  if (m.padding_bytes > 0) {
    uint8_t* zeros = nullptr;
    padding = b.CreateUninitializedVector(m.padding_bytes, &zeros);
    std::fill(zeros, zeros + m.padding_bytes, uint8_t{0});
  }
  return w::CreateHello(b, m.role, name, &m.device_limits, streams, padding, m.sent_unix_ms);
}
flatbuffers::Offset<w::Challenge> Write(Builder& b, const Challenge& m) {
  return w::CreateChallenge(b, Items(b, m.cookie), m.cookie_lifetime_ms);
}
flatbuffers::Offset<w::Connect> Write(Builder& b, const Connect& m) {
  const auto cookie = Items(b, m.cookie);
  const auto hello = Write(b, m.hello);
  // Absent when empty: a plain-mode Connect is byte for byte what it was before the key.
  const auto key = m.public_key.empty() ? 0 : Items(b, m.public_key);
  return w::CreateConnect(b, cookie, hello, key);
}
flatbuffers::Offset<w::Welcome> Write(Builder& b, const Welcome& m) {
  const auto granted = StructItems(b, m.granted);
  const ObjectSummary& o = m.object;
  const auto object = w::CreateObjectSummary(
      b, o.object_id, o.mesh_version, o.vertex_count, o.triangle_count, o.tet_count, &o.rest_bounds,
      o.frame_layout, o.visual_vertex_count, o.visual_triangle_count, o.visual_tex_coords);
  const auto name = Text(b, m.server_name);
  const auto key = m.public_key.empty() ? 0 : Items(b, m.public_key);
  const auto tool =
      m.tool ? w::CreateToolGeometry(b, m.tool->shape, m.tool->radius_m, m.tool->length_m) : 0;
  return w::CreateWelcome(b, m.session_id, m.tick_rate_hz, granted, object, m.ping_interval_ms,
                          m.warn_after_ms, m.drop_after_ms, name, key, tool,
                          m.gravity_m_per_s2 ? &*m.gravity_m_per_s2 : nullptr,
                          m.up ? &*m.up : nullptr);
}
flatbuffers::Offset<w::Reject> Write(Builder& b, const Reject& m) {
  return w::CreateReject(b, m.reason, Text(b, m.detail), m.min_version, m.max_version);
}
flatbuffers::Offset<w::Subscribe> Write(Builder& b, const Subscribe& m) {
  return w::CreateSubscribe(b, StructItems(b, m.streams));
}
flatbuffers::Offset<w::MeshRequest> Write(Builder& b, const MeshRequest& m) {
  return w::CreateMeshRequest(b, m.object_id, m.part);
}
flatbuffers::Offset<w::MeshChunk> Write(Builder& b, const MeshChunk& m) {
  const auto positions = ItemsIfAny(b, m.positions_m);
  const auto indices = ItemsIfAny(b, m.indices);
  const auto values = ItemsIfAny(b, m.values);
  return w::CreateMeshChunk(b, m.object_id, m.mesh_version, m.part, m.total_count, m.first_index,
                            m.count, m.chunk_index, m.chunk_count, positions, indices, values);
}
flatbuffers::Offset<w::MissingChunks> Write(Builder& b, const MissingChunks& m) {
  return w::CreateMissingChunks(b, m.object_id, m.mesh_version, m.part, Items(b, m.chunk_indices));
}
flatbuffers::Offset<w::ProbePose> Write(Builder& b, const ProbePose& m) {
  return w::CreateProbePose(b, m.probe_id, &m.pose, &m.linear_velocity_m_per_s,
                            &m.angular_velocity_rad_per_s, static_cast<w::ButtonBits>(m.buttons),
                            m.grasp);
}
flatbuffers::Offset<w::ContactModel> Write(Builder& b, const ContactModel& m) {
  const auto contacts = StructItems(b, m.contacts);
  return w::CreateContactModel(b, m.probe_id, m.pose_sequence, &m.pose, &m.force_n, &m.torque_n_m,
                               &m.stiffness_n_per_m, contacts, m.validity_radius_m, m.valid_for_ns,
                               static_cast<w::ContactFlags>(m.flags), m.sim_tick);
}
flatbuffers::Offset<w::ProxyState> Write(Builder& b, const ProxyState& m) {
  return w::CreateProxyState(b, m.probe_id, &m.pose, &m.linear_velocity_m_per_s, m.in_contact,
                             m.sim_tick);
}
flatbuffers::Offset<w::VertexFrameChunk> Write(Builder& b, const VertexFrameChunk& m) {
  const auto positions = ItemsIfAny(b, m.positions_m);
  const auto quantized = ItemsIfAny(b, m.quantized);
  return w::CreateVertexFrameChunk(b, m.object_id, m.mesh_version, m.frame_id, m.sim_tick,
                                   m.first_vertex, m.count, m.chunk_index, m.chunk_count,
                                   m.encoding, &m.bounds, positions, quantized);
}
flatbuffers::Offset<w::Stats> Write(Builder& b, const Stats& m) {
  return w::CreateStats(b, m.sim_tick, m.step_ms_median, m.step_ms_p99, m.step_ms_max,
                        m.ticks_missed, m.resets, m.sessions, m.datagrams_received,
                        m.datagrams_sent, m.datagrams_dropped, m.ticks_run, m.rotation_spread_rad);
}
flatbuffers::Offset<w::Command> Write(Builder& b, const Command& m) {
  return w::CreateCommand(b, m.command_id, m.kind, Text(b, m.argument));
}
flatbuffers::Offset<w::CommandResult> Write(Builder& b, const CommandResult& m) {
  return w::CreateCommandResult(b, m.command_id, m.error, Text(b, m.detail));
}
flatbuffers::Offset<w::Ping> Write(Builder& b, const Ping&) { return w::CreatePing(b); }
flatbuffers::Offset<w::Pong> Write(Builder& b, const Pong& m) {
  return w::CreatePong(b, m.ping_sequence);
}
flatbuffers::Offset<w::Goodbye> Write(Builder& b, const Goodbye& m) {
  return w::CreateGoodbye(b, m.reason);
}
flatbuffers::Offset<w::Error> Write(Builder& b, const Error& m) {
  return w::CreateError(b, m.code, Text(b, m.detail), m.offending_channel, m.offending_sequence);
}

}  // namespace

const char* DecodeResult::reason() const {
  if (gate != wire::GateError::kNone) return wire::GateErrorName(gate);
  return bad_field ? "bad_value" : "none";
}

DecodeResult Decode(std::span<const uint8_t> bytes, Datagram* out) {
  DecodeResult result;
  const w::Datagram* in = w::OpenDatagram(bytes, &result.gate);
  if (!in) return result;
  const w::Envelope& e = *in->envelope();
  if (!InRange(e.channel()) || !InRange(e.echo_channel())) {
    result.bad_field = "envelope.channel";
    return result;
  }
  out->envelope = {e.version(),      e.session_id(),   e.channel(),       e.sequence(),
                   e.send_time_ns(), e.echo_channel(), e.echo_sequence(), e.echo_send_time_ns(),
                   e.echo_hold_ns(), e.control_ack()};
  result.envelope_read = true;
  result.bad_field = ReadMessage(*in, &out->message);
  return result;
}

Encoder::Encoder() : builder_(2 * wire::kMaxDatagramBytes) {}

std::span<const uint8_t> Encoder::Encode(const Datagram& d) {
  builder_.Clear();
  const auto message =
      std::visit([this](const auto& m) { return Write(builder_, m).Union(); }, d.message);
  const Envelope& e = d.envelope;
  const auto envelope = w::CreateEnvelope(builder_, e.version, e.session_id, e.channel, e.sequence,
                                          e.send_time_ns, e.echo_channel, e.echo_sequence,
                                          e.echo_send_time_ns, e.echo_hold_ns, e.control_ack);
  const auto type = static_cast<w::Message>(d.message.index() + 1);
  builder_.FinishSizePrefixed(w::CreateDatagram(builder_, envelope, type, message),
                              wire::kFileIdentifier);
  if (builder_.GetSize() > wire::kMaxDatagramBytes) return {};
  return {builder_.GetBufferPointer(), builder_.GetSize()};
}

}  // namespace hapfem::protocol
