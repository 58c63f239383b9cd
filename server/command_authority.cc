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

uint32_t CommandAuthority::GrantedTo(wire::Role role) const {
  const auto r = static_cast<size_t>(role);
  return r < settings_.granted.size() ? settings_.granted[r] : 0;
}

std::optional<CommandRefusal> CommandAuthority::Check(uint32_t granted, wire::CommandKind kind,
                                                      BucketLevel* rate, int64_t now_ns) const {
  if (!(granted & AuthoritySettings::Bit(kind)))
    return CommandRefusal{wire::ErrorCode::NotAllowed, "this session may not send it"};
  if (!TakeToken(rate, settings_.commands_per_s, settings_.commands_burst, now_ns))
    return CommandRefusal{wire::ErrorCode::Busy, "too many commands: authority.commands_per_s"};
  return std::nullopt;
}

}  // namespace hapfem::server
