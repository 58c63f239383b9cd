#include "server/key_ring.h"

namespace hapfem::server {

KeyRing::Entry::Entry(const protocol::Key& k, const ClientCredential* c)
    : key(k), sealer(k), credential(c) {}

KeyRing::KeyRing(const std::optional<protocol::Key>& shared,
                 const std::vector<ClientCredential>& clients) {
  entries_.reserve(clients.size() + 1);
  if (shared) {
    entries_.emplace_back(*shared, nullptr);
    by_id_[0] = 0;  // an older client's handshake names no key
  }
  for (const ClientCredential& c : clients) entries_.emplace_back(c.key, &c);
  for (size_t i = 0; i < entries_.size(); ++i) by_id_[entries_[i].sealer.key_id()] = i;
}

const KeyRing::Entry* KeyRing::Find(uint64_t key_id) const {
  const auto it = by_id_.find(key_id);
  return it == by_id_.end() ? nullptr : &entries_[it->second];
}

}  // namespace hapfem::server
