#pragma once
// Random valid values of every protocol message type, from a seed (tests and the corpus tool).

#include <cmath>
#include <random>
#include <string>

#include "protocol/chunking.h"
#include "protocol/messages.h"

namespace hapfem::protocol {

namespace w = wire;

// Every call with the same seed gives the same messages.
class RandomMessages {
 public:
  explicit RandomMessages(uint32_t seed) : rng_(seed) {}

  Datagram Make(size_t type) {
    Datagram d;
    d.envelope = {w::kProtocolVersion,
                  rng_(),
                  Pick<w::Channel>(),
                  static_cast<uint32_t>(rng_()),
                  static_cast<int64_t>(rng_()) << 20,
                  Pick<w::Channel>(),
                  static_cast<uint32_t>(rng_()),
                  static_cast<int64_t>(rng_()) << 20,
                  static_cast<int64_t>(rng_() % 1'000'000),
                  static_cast<uint32_t>(rng_())};
    d.message = MakeMessage(type);
    return d;
  }

 private:
  template <typename E>
  E Pick() {
    return static_cast<E>(rng_() % (static_cast<uint32_t>(E::MAX) + 1));
  }
  float Real(float lo = -10.0f, float hi = 10.0f) {
    return std::uniform_real_distribution<float>(lo, hi)(rng_);
  }
  size_t Count(size_t max) { return rng_() % (max + 1); }
  w::Vec3 Vector() { return w::Vec3(Real(), Real(), Real()); }
  w::Quat Orientation() {
    float q[4] = {Real(-1, 1), Real(-1, 1), Real(-1, 1), Real(-1, 1)};
    const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) + 1e-6f;
    return w::Quat(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
  }
  w::Pose PoseValue() { return w::Pose(Vector(), Orientation()); }
  w::Mat3 Matrix() {
    std::array<float, 9> m;
    for (float& v : m) v = Real();
    return w::Mat3(flatbuffers::span<const float, 9>(m));
  }
  w::Bounds BoundsValue() {
    const w::Vec3 lo = Vector();
    return w::Bounds(lo, w::Vec3(lo.x() + Real(0, 1), lo.y() + Real(0, 1), lo.z() + Real(0, 1)));
  }
  template <size_t N>
  BoundedString<N> Text(size_t max) {
    std::string s(Count(max), 'a');
    for (char& c : s) c = static_cast<char>('a' + rng_() % 26);
    BoundedString<N> out;
    out.Assign(s);
    return out;
  }
  template <size_t N>
  BoundedVector<w::StreamRate, N> Streams() {
    BoundedVector<w::StreamRate, N> v;
    for (size_t i = Count(N); i > 0; --i)
      v.PushBack(w::StreamRate(Pick<w::Stream>(), Real(0, 1000)));
    return v;
  }
  BoundedVector<uint8_t, kCookieBytes> Cookie() {
    BoundedVector<uint8_t, kCookieBytes> c;
    for (size_t i = 0; i < kCookieBytes; ++i) c.PushBack(static_cast<uint8_t>(rng_()));
    return c;
  }
  // A sealed-mode key half of the time, none (plain mode) the other half.
  BoundedVector<uint8_t, kPublicKeyBytes> PublicKeyValue() {
    BoundedVector<uint8_t, kPublicKeyBytes> k;
    if (rng_() % 2)
      for (size_t i = 0; i < kPublicKeyBytes; ++i) k.PushBack(static_cast<uint8_t>(rng_()));
    return k;
  }
  Hello HelloValue() {
    Hello h;
    h.role = Pick<w::Role>();
    h.client_name = Text<kMaxNameBytes>(kMaxNameBytes);
    h.device_limits = w::DeviceLimits(Real(0, 12), Real(0, 5000), Real(0, 10));
    h.streams = Streams<kMaxStreams>();
    h.padding_bytes = Count(400);
    return h;
  }

  Message MakeMessage(size_t type) {
    switch (type) {
      case 0:
        return HelloValue();
      case 1:
        return Challenge{Cookie(), static_cast<uint32_t>(rng_())};
      case 2:
        return Connect{Cookie(), HelloValue(), PublicKeyValue()};
      case 3: {
        Welcome m;
        m.session_id = rng_() | 1;
        m.tick_rate_hz = Real(1, 2000);
        m.granted = Streams<kMaxStreams>();
        m.object = {static_cast<uint32_t>(rng_()), static_cast<uint32_t>(rng_()),
                    static_cast<uint32_t>(rng_()), static_cast<uint32_t>(rng_()),
                    static_cast<uint32_t>(rng_()), BoundsValue()};
        if (rng_() % 2 == 0) {  // a visual surface
          m.object.frame_layout =
              rng_() % 2 ? w::FrameLayout::BoundNodes : w::FrameLayout::VisualVertices;
          m.object.visual_vertex_count = static_cast<uint32_t>(rng_()) | 1;
          m.object.visual_triangle_count = static_cast<uint32_t>(rng_());
          m.object.visual_tex_coords = rng_() % 2 == 0;
        }
        m.ping_interval_ms = 1000;
        m.warn_after_ms = 3000;
        m.drop_after_ms = 10000;
        m.server_name = Text<kMaxNameBytes>(kMaxNameBytes);
        m.public_key = PublicKeyValue();
        if (rng_() % 4 != 0) {  // an older server's Welcome (without them) one time in four
          m.tool = ToolGeometry{Pick<w::ToolShape>(), Real(1e-3f, 0.05f), Real(0, 0.2f)};
          m.gravity_m_per_s2 = Vector();
          const w::Vec3 g(Real(1, 2), Real(), Real());  // never near zero
          const float n = std::sqrt(g.x() * g.x() + g.y() * g.y() + g.z() * g.z());
          m.up = w::Vec3(g.x() / n, g.y() / n, g.z() / n);
        }
        return m;
      }
      case 4:
        return Reject{Pick<w::RejectReason>(), Text<kMaxDetailBytes>(kMaxDetailBytes), 1, 1};
      case 5:
        return Subscribe{Streams<kMaxStreams>()};
      case 6:
        return MeshRequest{static_cast<uint32_t>(rng_()), Pick<w::MeshPart>()};
      case 7: {
        MeshChunk m;
        m.object_id = 3;
        m.mesh_version = 9;
        m.part = Pick<w::MeshPart>();
        const MeshPartShape shape = ShapeOf(m.part);
        m.count = static_cast<uint16_t>(Count(shape.per_chunk));
        m.first_index = static_cast<uint32_t>(Count(100000));
        m.total_count = m.first_index + m.count + static_cast<uint32_t>(Count(10));
        m.chunk_count = static_cast<uint16_t>(1 + Count(500));
        m.chunk_index = static_cast<uint16_t>(rng_() % m.chunk_count);
        for (uint32_t i = 0; i < shape.positions * m.count; ++i) m.positions_m.PushBack(Real());
        for (uint32_t i = 0; i < shape.indices * m.count; ++i)
          m.indices.PushBack(static_cast<uint32_t>(rng_()));
        for (uint32_t i = 0; i < shape.values * m.count; ++i) m.values.PushBack(Real());
        return m;
      }
      case 8: {
        MissingChunks m{static_cast<uint32_t>(rng_()), 2, Pick<w::MeshPart>(), {}};
        for (size_t i = Count(200); i > 0; --i)
          m.chunk_indices.PushBack(static_cast<uint16_t>(rng_()));
        return m;
      }
      case 9:
        return ProbePose{static_cast<uint8_t>(rng_()), PoseValue(), Vector(), Vector(),
                         static_cast<uint32_t>(rng_() & 15)};
      case 10: {
        ContactModel m;
        m.probe_id = static_cast<uint8_t>(rng_());
        m.pose_sequence = static_cast<uint32_t>(rng_());
        m.pose = PoseValue();
        m.force_n = Vector();
        m.torque_n_m = Vector();
        m.stiffness_n_per_m = Matrix();
        for (size_t i = Count(kMaxContacts); i > 0; --i)
          m.contacts.PushBack(w::Contact(Vector(), Vector(), Real(), Matrix()));
        m.validity_radius_m = Real(0, 0.01f);
        m.valid_for_ns = 3'000'000;
        m.flags = static_cast<uint32_t>(rng_() & 31);
        m.sim_tick = rng_();
        return m;
      }
      case 11:
        return ProxyState{static_cast<uint8_t>(rng_()), PoseValue(), Vector(), (rng_() & 1) != 0,
                          rng_()};
      case 12: {
        VertexFrameChunk m;
        m.object_id = 1;
        m.mesh_version = 2;
        m.frame_id = static_cast<uint32_t>(rng_());
        m.sim_tick = rng_();
        m.first_vertex = static_cast<uint32_t>(Count(20000));
        m.encoding = Pick<w::VertexEncoding>();
        const bool q = m.encoding == w::VertexEncoding::Quantized16;
        m.count = static_cast<uint16_t>(Count(q ? 160 : 80));
        m.chunk_count = static_cast<uint16_t>(1 + Count(300));
        m.chunk_index = static_cast<uint16_t>(rng_() % m.chunk_count);
        m.bounds = BoundsValue();
        for (int i = 0; i < 3 * m.count; ++i) {
          if (q) m.quantized.PushBack(static_cast<uint16_t>(rng_()));
          if (!q) m.positions_m.PushBack(Real());
        }
        return m;
      }
      case 13:
        return Stats{rng_(),
                     Real(0, 1),
                     Real(0, 2),
                     Real(0, 5),
                     rng_(),
                     rng_(),
                     static_cast<uint16_t>(rng_()),
                     rng_(),
                     rng_(),
                     rng_(),
                     rng_()};
      case 14:
        return Command{static_cast<uint32_t>(rng_()), Pick<w::CommandKind>(),
                       Text<kMaxNameBytes>(kMaxNameBytes)};
      case 15:
        return CommandResult{static_cast<uint32_t>(rng_()), Pick<w::ErrorCode>(),
                             Text<kMaxDetailBytes>(kMaxDetailBytes)};
      case 16:
        return Ping{};
      case 17:
        return Pong{static_cast<uint32_t>(rng_())};
      case 18:
        return Goodbye{Pick<w::GoodbyeReason>()};
      default:
        return Error{Pick<w::ErrorCode>(), Text<kMaxDetailBytes>(kMaxDetailBytes),
                     Pick<w::Channel>(), static_cast<uint32_t>(rng_())};
    }
  }

  std::mt19937_64 rng_;
};

}  // namespace hapfem::protocol
