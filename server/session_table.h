#pragma once
// The open sessions (docs/PROTOCOL.md section 5): each by its id and by its peer's address and
// port, the probe slot each holds, and the caps on how many there are (sessions.max_sessions,
// max_sessions_per_address, max_haptic_sessions). It hands out the ids and the slots; telling
// the simulation that a slot is taken or free is its owner's job. Network thread only; opening
// a session allocates, nothing else does.

#include <array>
#include <cstdint>
#include <unordered_map>

#include <asio/ip/udp.hpp>

#include "server/session.h"
#include "server/sim_types.h"

namespace hapfem::server {

class SessionTable {
 public:
  struct Limits {
    int max_sessions = 16;
    int max_per_address = 8;
    int max_probes = 4;  // at most kMaxProbes
  };
  explicit SessionTable(const Limits& limits);

  enum class Refusal {
    kNone,
    kFull,         // max_sessions are open
    kAddressFull,  // max_per_address are open from that address
  };
  /// Whether a session from `address` may open now.
  Refusal CanOpen(const asio::ip::address& address) const;
  /// Whether a probe slot is free (fewer than max_probes are held).
  bool probe_free() const;
  /// Opens a session from `peer` with a fresh random id (never 0, never one open), holding a
  /// probe slot if `needs_probe` (and one is free). Call CanOpen (and probe_free) first; the
  /// caller fills in the rest.
  Session& Open(const asio::ip::udp::endpoint& peer, bool needs_probe);
  /// Frees the session's probe slot (it keeps its session). @returns the slot, or -1.
  int ReleaseProbe(Session* s);
  /// Closes the session. @returns the probe slot it held, or -1 (none, or no such session).
  int Remove(uint64_t id);

  Session* Find(uint64_t id);
  Session* FindByPeer(const asio::ip::udp::endpoint& peer);
  size_t size() const { return sessions_.size(); }
  bool empty() const { return sessions_.empty(); }
  /// Probe slots held.
  int probes_held() const;

  // In no particular order.
  auto begin() { return sessions_.begin(); }
  auto end() { return sessions_.end(); }
  auto begin() const { return sessions_.begin(); }
  auto end() const { return sessions_.end(); }

 private:
  Limits limits_;
  std::unordered_map<uint64_t, Session> sessions_;
  std::unordered_map<asio::ip::udp::endpoint, uint64_t> session_of_peer_;
  std::array<uint64_t, kMaxProbes> probe_owner_{};  // the session holding each slot; 0: free
};

}  // namespace hapfem::server
