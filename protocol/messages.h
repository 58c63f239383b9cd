#pragma once
// Plain C++ forms of the protocol's messages (protocol/hapfem.fbs documents every field, its
// unit and frame). Every variable part has a fixed capacity that a 1200-byte datagram cannot
// exceed, so a Datagram value never allocates: decoding into one, copying it through a queue
// and encoding from it are allocation-free. The fixed-size parts are the schema's own structs.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <variant>

#include "protocol/wire.h"

namespace hapfem::protocol {

/// A vector of at most N elements stored inline.
template <typename T, size_t N>
class BoundedVector {
 public:
  static constexpr size_t kCapacity = N;
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T* data() const { return items_.data(); }
  const T* begin() const { return items_.data(); }
  const T* end() const { return items_.data() + size_; }
  const T& operator[](size_t i) const { return items_[i]; }
  T& operator[](size_t i) { return items_[i]; }
  /// False (and unchanged) if the values do not fit.
  bool Assign(std::span<const T> values) {
    if (values.size() > N) return false;
    std::copy(values.begin(), values.end(), items_.begin());
    size_ = values.size();
    return true;
  }
  bool PushBack(const T& value) {
    if (size_ == N) return false;
    items_[size_++] = value;
    return true;
  }
  void Clear() { size_ = 0; }

 private:
  std::array<T, N> items_{};
  size_t size_ = 0;
};

/// UTF-8 text of at most N bytes, inline.
template <size_t N>
class BoundedString {
 public:
  static constexpr size_t kCapacity = N;
  std::string_view view() const { return {chars_.data(), size_}; }
  bool Assign(std::string_view text) {
    if (text.size() > N) return false;
    std::copy(text.begin(), text.end(), chars_.begin());
    size_ = text.size();
    return true;
  }

 private:
  std::array<char, N> chars_{};
  size_t size_ = 0;
};

// Capacities: what the protocol allows (docs/PROTOCOL.md "Limits").
inline constexpr size_t kMaxNameBytes = 64;
inline constexpr size_t kMaxDetailBytes = 128;
inline constexpr size_t kCookieBytes = 32;
inline constexpr size_t kMaxStreams = 8;
inline constexpr size_t kMaxContacts = 4;
inline constexpr size_t kMaxMissingChunks = 256;
inline constexpr size_t kMaxHelloPadding = 1024;
inline constexpr size_t kMaxChunkFloats = 3 * 90;      // vertex or rest positions per chunk
inline constexpr size_t kMaxChunkIndices = 3 * 100;    // triangle indices per chunk
inline constexpr size_t kMaxChunkQuantized = 3 * 180;  // quantized coordinates per chunk

struct Envelope {
  uint16_t version = wire::kProtocolVersion;
  uint64_t session_id = 0;
  wire::Channel channel = wire::Channel::Control;
  uint32_t sequence = 0;
  int64_t send_time_ns = 0;
  wire::Channel echo_channel = wire::Channel::Control;
  uint32_t echo_sequence = 0;
  int64_t echo_send_time_ns = 0;
  int64_t echo_hold_ns = 0;
  uint32_t control_ack = 0;
  bool operator==(const Envelope&) const = default;
};

struct Hello {
  wire::Role role = wire::Role::Haptic;
  BoundedString<kMaxNameBytes> client_name;
  wire::DeviceLimits device_limits;
  BoundedVector<wire::StreamRate, kMaxStreams> streams;
  size_t padding_bytes = 0;   // zero bytes sent to reach the challenge's size
  uint64_t sent_unix_ms = 0;  // the client's wall clock at sending; 0: absent
};
struct Challenge {
  BoundedVector<uint8_t, kCookieBytes> cookie;
  uint32_t cookie_lifetime_ms = 0;
};
inline constexpr size_t kPublicKeyBytes = 32;
struct Connect {
  BoundedVector<uint8_t, kCookieBytes> cookie;
  Hello hello;
  BoundedVector<uint8_t, kPublicKeyBytes> public_key;  // sealed mode only
};
struct ObjectSummary {
  uint32_t object_id = 0, mesh_version = 0, vertex_count = 0, triangle_count = 0, tet_count = 0;
  wire::Bounds rest_bounds;
  // The visual surface (appended; absent from an older server: Surface, none).
  wire::FrameLayout frame_layout = wire::FrameLayout::Surface;
  uint32_t visual_vertex_count = 0, visual_triangle_count = 0;
  bool visual_tex_coords = false;
};
struct ToolGeometry {
  wire::ToolShape shape = wire::ToolShape::Sphere;
  float radius_m = 0, length_m = 0;  // m; radius > 0, length >= 0 (0 for a sphere)
};
struct Welcome {
  uint64_t session_id = 0;
  float tick_rate_hz = 0;
  BoundedVector<wire::StreamRate, kMaxStreams> granted;
  ObjectSummary object;
  uint32_t ping_interval_ms = 0, warn_after_ms = 0, drop_after_ms = 0;
  BoundedString<kMaxNameBytes> server_name;
  BoundedVector<uint8_t, kPublicKeyBytes> public_key;  // sealed mode only
  // Absent from an older server (appended fields, docs/PROTOCOL.md section 8).
  std::optional<ToolGeometry> tool;
  std::optional<wire::Vec3> gravity_m_per_s2, up;
};
struct Reject {
  wire::RejectReason reason = wire::RejectReason::BadRequest;
  BoundedString<kMaxDetailBytes> detail;
  uint16_t min_version = 0, max_version = 0;
};
struct Subscribe {
  BoundedVector<wire::StreamRate, kMaxStreams> streams;
};
struct MeshRequest {
  uint32_t object_id = 0;
  wire::MeshPart part = wire::MeshPart::RestPositions;
};
struct MeshChunk {
  uint32_t object_id = 0, mesh_version = 0;
  wire::MeshPart part = wire::MeshPart::RestPositions;
  uint32_t total_count = 0, first_index = 0;
  uint16_t count = 0, chunk_index = 0, chunk_count = 0;
  BoundedVector<float, kMaxChunkFloats> positions_m;  // RestPositions
  BoundedVector<uint32_t, kMaxChunkIndices> indices;  // Triangles, VisualTriangles, VisualBinding
  BoundedVector<float, kMaxChunkFloats> values;  // VisualBinding, VisualNormals, VisualTexCoords
};
struct MissingChunks {
  uint32_t object_id = 0, mesh_version = 0;
  wire::MeshPart part = wire::MeshPart::RestPositions;
  BoundedVector<uint16_t, kMaxMissingChunks> chunk_indices;
};
struct ProbePose {
  uint8_t probe_id = 0;
  wire::Pose pose;
  wire::Vec3 linear_velocity_m_per_s;
  wire::Vec3 angular_velocity_rad_per_s;
  uint32_t buttons = 0;
  bool grasp = false;  // hold the surface under the tool
};
struct ContactModel {
  uint8_t probe_id = 0;
  uint32_t pose_sequence = 0;
  wire::Pose pose;
  wire::Vec3 force_n, torque_n_m;
  wire::Mat3 stiffness_n_per_m;
  BoundedVector<wire::Contact, kMaxContacts> contacts;
  float validity_radius_m = 0;
  uint32_t valid_for_ns = 0;
  uint32_t flags = 0;  // wire::ContactFlags bits
  uint64_t sim_tick = 0;
};
struct ProxyState {
  uint8_t probe_id = 0;
  wire::Pose pose;
  wire::Vec3 linear_velocity_m_per_s;
  bool in_contact = false;
  uint64_t sim_tick = 0;
};
struct VertexFrameChunk {
  uint32_t object_id = 0, mesh_version = 0, frame_id = 0;
  uint64_t sim_tick = 0;
  uint32_t first_vertex = 0;
  uint16_t count = 0, chunk_index = 0, chunk_count = 0;
  wire::VertexEncoding encoding = wire::VertexEncoding::Float32;
  wire::Bounds bounds;
  BoundedVector<float, kMaxChunkFloats> positions_m;      // Float32
  BoundedVector<uint16_t, kMaxChunkQuantized> quantized;  // Quantized16
};
struct Stats {
  uint64_t sim_tick = 0;
  float step_ms_median = 0, step_ms_p99 = 0, step_ms_max = 0;
  uint64_t ticks_missed = 0, resets = 0;
  uint16_t sessions = 0;
  uint64_t datagrams_received = 0, datagrams_sent = 0, datagrams_dropped = 0;
  uint64_t ticks_run = 0;         // ticks_run + ticks_missed = sim_tick + 1
  float rotation_spread_rad = 0;  // the grouped solver's accuracy indicator, rad
};
struct Command {
  uint32_t command_id = 0;
  wire::CommandKind kind = wire::CommandKind::Reset;
  BoundedString<kMaxNameBytes> argument;
};
struct CommandResult {
  uint32_t command_id = 0;
  wire::ErrorCode error = wire::ErrorCode::None;
  BoundedString<kMaxDetailBytes> detail;
};
struct Ping {};
struct Pong {
  uint32_t ping_sequence = 0;
};
struct Goodbye {
  wire::GoodbyeReason reason = wire::GoodbyeReason::ClientQuit;
};
struct Error {
  wire::ErrorCode code = wire::ErrorCode::None;
  BoundedString<kMaxDetailBytes> detail;
  wire::Channel offending_channel = wire::Channel::Control;
  uint32_t offending_sequence = 0;
};

/// One alternative per union member of the schema, in the schema's order.
using Message =
    std::variant<Hello, Challenge, Connect, Welcome, Reject, Subscribe, MeshRequest, MeshChunk,
                 MissingChunks, ProbePose, ContactModel, ProxyState, VertexFrameChunk, Stats,
                 Command, CommandResult, Ping, Pong, Goodbye, Error>;

struct Datagram {
  Envelope envelope;
  Message message;
};

/// Whether a Control message is reliable: it takes a sequence of its own and is kept and
/// retransmitted as first sent until acknowledged (docs/PROTOCOL.md section 4). Every one but
/// Ping, Pong and Goodbye, and the stateless answers before a session, Challenge and Reject.
inline bool IsReliableControl(const Message& m) {
  return !std::holds_alternative<Ping>(m) && !std::holds_alternative<Pong>(m) &&
         !std::holds_alternative<Goodbye>(m) && !std::holds_alternative<Challenge>(m) &&
         !std::holds_alternative<Reject>(m);
}

/// Whether `d` is a reliable Control datagram. A retransmission's echo fields describe its first
/// sending, so round trips are not measured from these (Karn's rule).
inline bool IsReliableControl(const Datagram& d) {
  return d.envelope.channel == wire::Channel::Control && IsReliableControl(d.message);
}

}  // namespace hapfem::protocol
