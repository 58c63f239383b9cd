#include "clients/client.h"

#include <algorithm>
#include <array>
#include <chrono>

namespace hapfem::client {
namespace {

constexpr size_t kResultsKept = 64;
constexpr int kDrainPerWake = 256;  // datagrams handled per wake-up before the timers

// Whether a later handshake can get past what closed a connection: a lost session or a
// passing refusal, not a goodbye of our own, a bad request or another version.
bool Mendable(CloseReason reason, const std::optional<protocol::Reject>& reject) {
  switch (reason) {
    case CloseReason::kRejected: {
      const wire::RejectReason r = reject->reason;
      return r == wire::RejectReason::ShuttingDown || r == wire::RejectReason::ServerFull ||
             r == wire::RejectReason::RoleUnavailable || r == wire::RejectReason::CookieExpired ||
             r == wire::RejectReason::CookieInvalid;
    }
    case CloseReason::kNone:
    case CloseReason::kClientGoodbye:
      return false;
    case CloseReason::kNoAnswer:
    case CloseReason::kTimeout:
    case CloseReason::kControlLost:
    case CloseReason::kServerGoodbye:
      return true;
  }
  return false;
}

}  // namespace

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool UseKeyFile(const std::string& path, std::optional<protocol::Key>* key, std::string* error) {
  if (path.empty()) return true;
  *key = protocol::ReadKeyFile(path, error);
  return key->has_value();
}

Client::Client(ClientSettings settings)
    : settings_(std::move(settings)), socket_(settings_.host, settings_.port) {
  events_ = settings_.events;
  // Wrap the caller's callbacks: keep the command results, wake Connect on state changes.
  events_.on_command_result =
      [this, user = settings_.events.on_command_result](const protocol::CommandResult& r) {
        if (results_.size() == kResultsKept) results_.erase(results_.begin());
        results_.push_back(r);
        if (user) user(r);
      };
  events_.on_state = [this, user = settings_.events.on_state](ConnectionState s) {
    changed_.notify_all();
    if (user) user(s);
  };
  connection_ = MakeConnection();
}

std::unique_ptr<Connection> Client::MakeConnection() {
  return std::make_unique<Connection>(
      settings_.connection, events_,
      [this](std::span<const uint8_t> bytes) { return socket_.Send(bytes); });
}

void Client::MaybeReconnect(int64_t now_ns) {
  if (!settings_.reconnect.enabled || closing_) return;
  const Connection& c = *connection_;
  if (c.state() != ConnectionState::kClosed) closed_seen_ns_ = 0;
  bool start_over = false;
  if (c.state() == ConnectionState::kConnected) {
    start_over = now_ns - c.last_received_ns() > settings_.reconnect.silence_ms * 1'000'000LL;
  } else if (c.state() == ConnectionState::kClosed) {
    if (closed_seen_ns_ == 0) closed_seen_ns_ = now_ns;
    start_over = Mendable(c.close_reason(), c.reject()) &&
                 now_ns - closed_seen_ns_ >= RetryDelayNs(c.close_reason());
  }
  if (!start_over) return;
  closed_seen_ns_ = 0;
  connection_ = MakeConnection();
  connection_->Start(now_ns);
  ++reconnects_;
}

int64_t Client::RetryDelayNs(CloseReason reason) const {
  // A refused or unanswered handshake waits before the next (no flood of our own); a lost
  // session starts over at once.
  const bool wait = reason == CloseReason::kRejected || reason == CloseReason::kNoAnswer;
  return wait ? settings_.reconnect.retry_ms * 1'000'000LL : 0;
}

Client::~Client() { Close(); }

void Client::Start() {
  std::lock_guard lock(mutex_);
  if (connection_->state() != ConnectionState::kIdle) return;
  connection_->Start(NowNs());
  thread_ = std::thread([this] { Run(); });
}

bool Client::Connect(int timeout_ms) {
  Start();
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] {
    const ConnectionState s = connection_->state();
    return s == ConnectionState::kConnected || s == ConnectionState::kClosed;
  });
  return connection_->state() == ConnectionState::kConnected;
}

void Client::Close() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    connection_->Close(NowNs());
  }
  // The network thread sends the remaining Goodbyes (10 ms apart) and then stops.
  if (thread_.joinable()) {
    for (int i = 0; i < 10; ++i) {
      {
        std::lock_guard lock(mutex_);
        if (connection_->finished()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    stop_ = true;
    thread_.join();
  }
}

void Client::Run() {
  std::array<uint8_t, 2048> buffer;
  while (!stop_) {
    int64_t wait_ns;
    {
      std::lock_guard lock(mutex_);
      wait_ns = connection_->next_poll_ns() - NowNs();
    }
    // Rounded up to whole milliseconds (poll's unit), at most 5.
    const int wait_ms =
        static_cast<int>(std::clamp<int64_t>((wait_ns + 999'999) / 1'000'000, 0, 5));
    size_t n = socket_.Receive(buffer, wait_ms);
    std::lock_guard lock(mutex_);
    for (int i = 0; n > 0 && i < kDrainPerWake; ++i) {
      connection_->Receive({buffer.data(), n}, NowNs());
      n = socket_.Receive(buffer, 0);
    }
    connection_->Poll(NowNs());
    MaybeReconnect(NowNs());
  }
}

uint32_t Client::SendPose(const protocol::ProbePose& pose) {
  std::lock_guard lock(mutex_);
  return connection_->SendPose(pose, NowNs());
}

uint32_t Client::SendCommand(wire::CommandKind kind, std::string_view argument) {
  std::lock_guard lock(mutex_);
  return connection_->SendCommand(kind, argument, NowNs());
}

bool Client::Subscribe(const std::vector<wire::StreamRate>& streams) {
  std::lock_guard lock(mutex_);
  return connection_->Subscribe(streams, NowNs());
}

std::optional<ContactSample> Client::contact_model() const {
  std::lock_guard lock(mutex_);
  return connection_->contact_model();
}

std::optional<protocol::ProxyState> Client::proxy_state() const {
  std::lock_guard lock(mutex_);
  return connection_->proxy_state();
}

std::vector<protocol::ProxyState> Client::proxy_states() const {
  std::lock_guard lock(mutex_);
  return connection_->proxy_states();
}

std::optional<protocol::Stats> Client::stats() const {
  std::lock_guard lock(mutex_);
  return connection_->stats();
}

std::optional<SurfaceMesh> Client::mesh() const {
  std::lock_guard lock(mutex_);
  return connection_->mesh();
}

std::optional<protocol::CommandResult> Client::command_result(uint32_t command_id) const {
  std::lock_guard lock(mutex_);
  for (const protocol::CommandResult& r : results_)
    if (r.command_id == command_id) return r;
  return std::nullopt;
}

std::optional<FrameStamp> Client::CopyFrame(std::span<float> positions_m, size_t* floats) const {
  std::lock_guard lock(mutex_);
  if (connection_->counters().frames_completed == 0) return std::nullopt;
  const std::span<const float> p = connection_->frame_positions();
  *floats = p.size();
  if (p.size() <= positions_m.size()) std::copy(p.begin(), p.end(), positions_m.begin());
  return FrameStamp{connection_->newest_frame(), connection_->newest_frame_tick()};
}

std::optional<FrameStamp> Client::CopyFrame(std::vector<float>* positions_m) const {
  // Sized to the frame, then copied into (the lock is recursive: one critical section).
  std::lock_guard lock(mutex_);
  positions_m->resize(connection_->frame_positions().size());
  size_t floats = 0;
  return CopyFrame(std::span<float>(*positions_m), &floats);
}

ClientStatus Client::status() const {
  std::lock_guard lock(mutex_);
  ClientStatus s;
  const Connection& c = *connection_;
  s.state = c.state();
  s.close_reason = c.close_reason();
  s.welcome = c.welcome();
  s.reject = c.reject();
  s.clock_valid = c.clock().valid();
  if (s.clock_valid) {
    s.smoothed_rtt_ns = c.clock().smoothed_rtt_ns();
    s.min_rtt_ns = c.clock().min_rtt_ns();
    s.clock_offset_ns = c.clock().offset_ns();
  }
  s.counters = c.counters();
  s.frames_seen = c.frames_seen();
  s.reconnects = reconnects_;
  return s;
}

}  // namespace hapfem::client
