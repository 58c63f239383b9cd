#pragma once
// Who may send which command (docs/OPERATIONS.md "Authority"): the commands each role is
// granted by the daemon config's [authority] section (a client with a credential of its own
// has that credential's instead, fixed when its session opens), and how often one session may
// command.
// By default a haptic session may send every command and no other role any: a viewer or an
// observer cannot change what a haptic user feels. Fault injection also needs
// testing.fault_injection. Network thread only; no allocation after construction.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "protocol/messages.h"
#include "server/rate_limiter.h"

namespace hapfem::server {

struct AuthoritySettings {
  /// Per role (indexed by wire::Role), one bit per wire::CommandKind granted.
  std::array<uint32_t, 4> granted{};
  double commands_per_s = 2.0;  // each session's command rate (burst: commands_burst)
  double commands_burst = 8.0;
  AuthoritySettings();  // the defaults above: every command to haptic sessions, none to others

  static constexpr uint32_t Bit(wire::CommandKind kind) {
    return uint32_t{1} << static_cast<unsigned>(kind);
  }
  static constexpr uint32_t kEveryCommand =
      (uint32_t{1} << (static_cast<unsigned>(wire::CommandKind::MAX) + 1)) - 1;
};

/// "Reset", "LoadScene", ... as the [authority] lists and the CommandResult details name them;
/// nullopt for any other word.
std::optional<wire::CommandKind> CommandKindNamed(std::string_view name);

/// Why a command is refused before it is carried out.
struct CommandRefusal {
  wire::ErrorCode code;  // NotAllowed (not granted), Busy (rate)
  const char* detail;    // for the CommandResult: names the rule, no server state
};

class CommandAuthority {
 public:
  explicit CommandAuthority(const AuthoritySettings& settings) : settings_(settings) {}

  /// The commands [authority] grants a session of `role` (AuthoritySettings::Bit each).
  uint32_t GrantedTo(wire::Role role) const;
  /// Decides a command of a session granted `granted`, charging its rate bucket `rate` when
  /// it may send it. @returns the refusal, or nothing if it may go ahead.
  std::optional<CommandRefusal> Check(uint32_t granted, wire::CommandKind kind, BucketLevel* rate,
                                      int64_t now_ns) const;

 private:
  AuthoritySettings settings_;
};

}  // namespace hapfem::server
