#pragma once
// Who may open a sealed session (docs/OPERATIONS.md "Credentials"): the daemon's shared key
// (security.key_file; its sessions may send the commands [authority] grants their role) and
// each client's own key ([[security.client]]: its roles and its commands, WireGuard's peers
// being the model). A sealed handshake datagram names its key by the key id in its header
// (protocol::KeyId); an older client's 0 names the shared key. Built at start-up; Find is for
// the network thread, allocates nothing and is realtime-safe.

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "protocol/sealing.h"

namespace hapfem::server {

/// One client's credential as the daemon config names it.
struct ClientCredential {
  std::string name;       // for the log and for messages
  protocol::Key key{};    // the client's --key-file holds the same 64 digits
  uint32_t roles = 0;     // one bit per wire::Role it may connect as
  uint32_t commands = 0;  // one bit per wire::CommandKind it may send (AuthoritySettings::Bit)
};

class KeyRing {
 public:
  /// A key a handshake may open with.
  struct Entry {
    Entry(const protocol::Key& key, const ClientCredential* credential);
    protocol::Key key;
    protocol::HandshakeSealer sealer;
    const ClientCredential* credential;  // null: the shared key (grants by role)
  };

  /// @param clients must outlive the ring (the daemon config's). Key ids must be distinct
  /// (the config checks it).
  KeyRing(const std::optional<protocol::Key>& shared, const std::vector<ClientCredential>& clients);

  /// No key at all: the plain mode.
  bool empty() const { return entries_.empty(); }
  /// The entry whose key id a sealed handshake header names, or null.
  const Entry* Find(uint64_t key_id) const;

 private:
  std::vector<Entry> entries_;
  std::unordered_map<uint64_t, size_t> by_id_;  // key id -> entry (0 too, for the shared key)
};

}  // namespace hapfem::server
