#include "server/stream_schedule.h"

#include <algorithm>
#include <cmath>

namespace hapfem::server {
namespace {

// A granted rate is positive and at least wire::kSlowestStreamHz (SessionManager::Grant): the
// period is at most 100 s, far inside int64.
int64_t PeriodNs(float hz) { return static_cast<int64_t>(1e9 / hz); }

}  // namespace

StreamGrants GrantStreams(wire::Role role, std::span<const wire::StreamRate> wanted, float tick_hz,
                          float display_hz) {
  const bool haptic = role == wire::Role::Haptic, load = role == wire::Role::LoadTest;
  const bool viewer = role == wire::Role::Viewer;
  constexpr float kMaxStatsHz = 10;
  StreamGrants g;
  if (haptic) g.contact_models_hz = tick_hz;  // the haptic contract: a model every tick
  for (const wire::StreamRate& r : wanted) {
    const float hz = std::isfinite(r.rate_hz()) && r.rate_hz() > 0
                         ? std::max(r.rate_hz(), wire::kSlowestStreamHz)
                         : 0.0f;
    switch (r.stream()) {
      case wire::Stream::ContactModels:
        if (load) g.contact_models_hz = hz > 0 ? tick_hz : 0;
        break;
      case wire::Stream::ProxyStates:
        g.proxy_states_hz = std::min(hz, display_hz);
        break;
      case wire::Stream::VertexFrames:
        if (viewer || load) g.vertex_frames_hz = std::min(hz, display_hz);
        break;
      case wire::Stream::Stats:
        g.stats_hz = std::min(hz, kMaxStatsHz);
        break;
    }
  }
  return g;
}

void StreamSchedule::Start(const StreamGrants& grants, int64_t now_ns) {
  grants_ = grants;
  next_ns_.fill(now_ns);
}

float StreamSchedule::RateHz(wire::Stream stream) const {
  switch (stream) {
    case wire::Stream::ContactModels:
      return grants_.contact_models_hz;
    case wire::Stream::ProxyStates:
      return grants_.proxy_states_hz;
    case wire::Stream::VertexFrames:
      return grants_.vertex_frames_hz;
    case wire::Stream::Stats:
      return grants_.stats_hz;
  }
  return 0;
}

bool StreamSchedule::TakeDue(wire::Stream stream, int64_t now_ns) {
  const float hz = RateHz(stream);
  if (!(hz > 0)) return false;
  if (stream == wire::Stream::ContactModels) return true;
  int64_t& next = next_ns_[static_cast<size_t>(stream)];
  if (now_ns < next) return false;
  const int64_t period_ns = PeriodNs(hz);
  next = next + period_ns > now_ns ? next + period_ns : now_ns + period_ns;
  return true;
}

}  // namespace hapfem::server
