// libFuzzer target: the server's session state machine (SessionManager: the handshake, the
// sessions, control, commands, mesh requests, timers), without sockets. The input is a script
// of records, each starting with an operation byte:
//   0: a raw datagram        [source][length: 2 bytes][bytes]
//   1: a handshake           [source][role]  — a valid Hello, then a Connect with the cookie
//                                               the server answered (so the fuzzer gets past
//                                               the keyed cookie)
//   2: a session datagram    [source][length: 2 bytes][bytes] — if the bytes decode, they are
//                                               re-encoded with that source's session id
//   3: time passes           [ms: 2 bytes] — then Service()
// from up to 8 loopback sources. After every record the ledger must hold exactly (received =
// applied + dropped) and the sessions stay within their limit; any crash, sanitizer report or
// leak is a finding. The simulation is built once and never ticks; each input gets a new
// SessionManager, with the command queue drained before it.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "protocol/codec.h"
#include "server/daemon_config.h"
#include "server/scene_loader.h"
#include "server/session_manager.h"
#include "server/simulation.h"
#include "test_scene_text.h"

namespace {

using namespace hapfem;
using server::SessionManager;

constexpr int kSources = 8;

// What the server sent each source: the newest cookie and session id, decoded on the way.
class CapturingSink final : public server::DatagramSink {
 public:
  bool Send(const asio::ip::udp::endpoint& to, std::span<const uint8_t> bytes) override {
    aligned_.assign((bytes.size() + 7) / 8, 0);
    std::copy(bytes.begin(), bytes.end(), reinterpret_cast<uint8_t*>(aligned_.data()));
    if (protocol::Decode({reinterpret_cast<const uint8_t*>(aligned_.data()), bytes.size()}, &d_)
            .ok()) {
      Peer& p = peers_[to.port()];
      if (const auto* c = std::get_if<protocol::Challenge>(&d_.message)) p.cookie = c->cookie;
      if (const auto* w = std::get_if<protocol::Welcome>(&d_.message)) p.session = w->session_id;
    }
    return true;
  }
  struct Peer {
    protocol::BoundedVector<uint8_t, protocol::kCookieBytes> cookie;
    uint64_t session = 0;
  };
  std::map<uint16_t, Peer> peers_;

 private:
  std::vector<uint64_t> aligned_;
  protocol::Datagram d_;
};

struct World {
  server::DaemonConfig config;
  server::LoopMetrics metrics;
  std::unique_ptr<server::Simulation> simulation;

  World() {
    // No scene or recording folder exists: LoadScene and StartRecording fail before any file.
    config = server::ParseDaemonConfig(
        std::string("[recording]\ndirectory = \"/nonexistent/hapfem-fuzz\"\n") +
            server::testing::kSmallBeamScene,
        "fuzz.toml", "/nonexistent/hapfem-fuzz");
    auto scene = server::SceneLoader::Build(config.scene, config.contact, config.tick_rate_hz, 1);
    simulation = std::make_unique<server::Simulation>(server::SimulationSettingsFrom(config, -1),
                                                      std::move(scene), &metrics);
  }
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool Done() const { return at_ >= size_; }
  uint8_t Byte() { return at_ < size_ ? data_[at_++] : 0; }
  uint16_t Word() { return static_cast<uint16_t>(Byte() | (Byte() << 8)); }
  std::span<const uint8_t> Bytes(size_t n) {
    n = std::min(n, size_ - std::min(at_, size_));
    const std::span<const uint8_t> b(data_ + at_, n);
    at_ += n;
    return b;
  }

 private:
  const uint8_t* data_;
  size_t size_, at_ = 0;
};

asio::ip::udp::endpoint Source(uint8_t s) {
  return {asio::ip::make_address_v4("127.0.0.1"), static_cast<uint16_t>(40000 + s % kSources)};
}

void Check(const SessionManager& m, const server::DaemonConfig& c) {
  const server::NetCounters& n = m.counters();
  if (n.received != n.applied + n.total_dropped()) std::abort();
  if (m.sessions().size() > static_cast<size_t>(c.sessions.max_sessions)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static World world;
  // The commands of the last input, and any scene they carried, freed.
  while (world.simulation->commands().TryPop()) continue;
  CapturingSink sink;
  int64_t now_ns = 1'000'000'000;
  SessionManager manager(world.config, world.simulation.get(), &sink, now_ns);
  protocol::Encoder encoder;
  std::vector<uint64_t> aligned;
  const auto deliver = [&](const asio::ip::udp::endpoint& from, std::span<const uint8_t> bytes) {
    // Receive buffers are aligned; so is this copy.
    aligned.assign((bytes.size() + 7) / 8, 0);
    std::copy(bytes.begin(), bytes.end(), reinterpret_cast<uint8_t*>(aligned.data()));
    manager.OnDatagram(from, {reinterpret_cast<const uint8_t*>(aligned.data()), bytes.size()},
                       now_ns);
  };
  const auto encode_and_deliver = [&](const asio::ip::udp::endpoint& from,
                                      const protocol::Datagram& d) {
    const std::span<const uint8_t> bytes = encoder.Encode(d);
    if (!bytes.empty()) deliver(from, std::vector<uint8_t>(bytes.begin(), bytes.end()));
  };

  Reader in(data, size);
  for (int record = 0; record < 256 && !in.Done(); ++record) {
    const uint8_t op = in.Byte() % 4;
    if (op == 0 || op == 2) {
      const asio::ip::udp::endpoint from = Source(in.Byte());
      const std::span<const uint8_t> bytes = in.Bytes(in.Word() % 1400);
      protocol::Datagram d;
      std::vector<uint64_t> copy((bytes.size() + 7) / 8);
      std::copy(bytes.begin(), bytes.end(), reinterpret_cast<uint8_t*>(copy.data()));
      if (op == 2 &&
          protocol::Decode({reinterpret_cast<const uint8_t*>(copy.data()), bytes.size()}, &d)
              .ok()) {
        d.envelope.session_id = sink.peers_[from.port()].session;
        encode_and_deliver(from, d);
      } else {
        deliver(from, bytes);
      }
    } else if (op == 1) {
      const asio::ip::udp::endpoint from = Source(in.Byte());
      protocol::Hello hello;
      hello.role = static_cast<wire::Role>(in.Byte() % 4);
      hello.client_name.Assign("fuzz");
      hello.device_limits = wire::DeviceLimits(3.3f, 400.0f, 2.0f);
      hello.padding_bytes = 256;
      protocol::Datagram d;
      d.envelope.channel = wire::Channel::Control;
      d.envelope.sequence = 1;
      d.message = hello;
      encode_and_deliver(from, d);
      protocol::Connect connect;
      connect.cookie = sink.peers_[from.port()].cookie;
      connect.hello = hello;
      d.envelope.sequence = 2;
      d.message = connect;
      encode_and_deliver(from, d);
    } else {
      now_ns += static_cast<int64_t>(in.Word()) * 1'000'000;
      manager.Service(now_ns);
    }
    Check(manager, world.config);
  }
  manager.BeginShutdown(now_ns);
  manager.Service(now_ns + 1'000'000'000);
  Check(manager, world.config);
  return 0;
}
