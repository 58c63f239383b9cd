#include "server/session_table.h"

#include <sodium.h>

#include <algorithm>

namespace hapfem::server {

SessionTable::SessionTable(const Limits& limits) : limits_(limits) {
  limits_.max_probes = std::clamp(limits_.max_probes, 0, kMaxProbes);
}

int SessionTable::probes_held() const {
  return static_cast<int>(std::count_if(probe_owner_.begin(), probe_owner_.end(),
                                        [](uint64_t owner) { return owner != 0; }));
}

SessionTable::Refusal SessionTable::CanOpen(const asio::ip::address& address) const {
  if (sessions_.size() >= static_cast<size_t>(limits_.max_sessions)) return Refusal::kFull;
  // One address cannot take every session: the others keep a way in.
  if (std::count_if(sessions_.begin(), sessions_.end(), [&](const auto& entry) {
        return entry.second.peer.address() == address;
      }) >= limits_.max_per_address) {
    return Refusal::kAddressFull;
  }
  return Refusal::kNone;
}

bool SessionTable::probe_free() const { return probes_held() < limits_.max_probes; }

Session& SessionTable::Open(const asio::ip::udp::endpoint& peer, bool needs_probe) {
  uint64_t id = 0;
  while (id == 0 || sessions_.count(id)) randombytes_buf(&id, sizeof id);
  Session& s = sessions_[id];
  s.id = id;
  s.peer = peer;
  session_of_peer_[peer] = id;
  if (needs_probe) {
    const auto free = std::find(probe_owner_.begin(), probe_owner_.end(), uint64_t{0});
    if (free != probe_owner_.end() && probe_free()) {
      *free = id;
      s.probe_slot = static_cast<int>(free - probe_owner_.begin());
    }
  }
  return s;
}

int SessionTable::ReleaseProbe(Session* s) {
  const int slot = s->probe_slot;
  if (slot >= 0) probe_owner_[slot] = 0;
  s->probe_slot = -1;
  return slot;
}

int SessionTable::Remove(uint64_t id) {
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) return -1;
  const int slot = ReleaseProbe(&it->second);
  session_of_peer_.erase(it->second.peer);
  sessions_.erase(it);
  return slot;
}

Session* SessionTable::Find(uint64_t id) {
  const auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : &it->second;
}

Session* SessionTable::FindByPeer(const asio::ip::udp::endpoint& peer) {
  const auto it = session_of_peer_.find(peer);
  return it == session_of_peer_.end() ? nullptr : &sessions_.at(it->second);
}

}  // namespace hapfem::server
