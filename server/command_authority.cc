#include "server/command_authority.h"

namespace hapfem::server {

AuthoritySettings::AuthoritySettings() {
  granted[static_cast<size_t>(wire::Role::Haptic)] = kEveryCommand;
}

std::optional<wire::CommandKind> CommandKindNamed(std::string_view name) {
  for (const wire::CommandKind kind : wire::EnumValuesCommandKind())
    if (name == wire::EnumNameCommandKind(kind)) return kind;
  return std::nullopt;
}

std::optional<CommandRefusal> CommandAuthority::Check(wire::Role role, wire::CommandKind kind,
                                                      BucketLevel* rate, int64_t now_ns) const {
  const auto r = static_cast<size_t>(role);
  if (r >= settings_.granted.size() || !(settings_.granted[r] & AuthoritySettings::Bit(kind)))
    return CommandRefusal{wire::ErrorCode::NotAllowed, "this session's role may not send it"};
  if (!TakeToken(rate, settings_.commands_per_s, settings_.commands_burst, now_ns))
    return CommandRefusal{wire::ErrorCode::Busy, "too many commands: authority.commands_per_s"};
  return std::nullopt;
}

}  // namespace hapfem::server
