#include "server/simulation.h"

#include <unistd.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "protocol/wire.h"
#include "server/recorder.h"

namespace hapfem::server {
namespace {

constexpr uint32_t Bit(wire::ContactFlags f) { return static_cast<uint32_t>(f); }

}  // namespace

SimulationSettings SimulationSettingsFrom(const DaemonConfig& c, int notify_fd) {
  SimulationSettings s;
  s.tool = c.probe.tool;
  s.pose_timeout_ns = c.probe.pose_timeout_ms * 1'000'000LL;
  s.frame_every_ticks =
      std::max(1, static_cast<int>(std::lround(c.tick_rate_hz / c.frames.max_rate_hz)));
  s.notify_fd = notify_fd;
  return s;
}

Simulation::Simulation(const SimulationSettings& settings, std::unique_ptr<SceneRuntime> scene,
                       LoopMetrics* metrics)
    : settings_(settings), metrics_(metrics), scene_(std::move(scene)) {}

Simulation::~Simulation() = default;

void Simulation::ApplyCommands(bool* reset_happened) noexcept {
  while (std::optional<SimCommand> c = commands_.TryPop()) {
    switch (c->kind) {
      case SimCommand::Kind::kReset:
        scene_->solver().ResetToRest(&scene_->state());
        scene_->contact().Reset();
        *reset_happened = true;
        break;
      case SimCommand::Kind::kPause:
        paused_ = true;
        break;
      case SimCommand::Kind::kResume:
        paused_ = false;
        break;
      case SimCommand::Kind::kSwapScene:
        // The old scene goes back to the network thread, which deletes it (no free here).
        // With one swap at a time the queue has room; if not, it is handed back next tick.
        retiring_ = std::move(scene_);
        scene_ = std::move(c->scene);
        *reset_happened = true;
        break;
      case SimCommand::Kind::kShutDown:
        shutting_down_ = true;
        break;
      case SimCommand::Kind::kStartRecording:
        // A replay starts from a solver just built: the body at rest, fresh force guards.
        scene_->solver().ResetToRest(&scene_->state());
        scene_->contact().Reset();
        for (int i = 0; i < kMaxProbes; ++i) guards_[i] = ForceGuard(inputs_[i].guard);
        *reset_happened = true;
        recorder_ = c->recorder;
        record_.command_count = 0;
        record_.paused = paused_;
        break;
      case SimCommand::Kind::kStopRecording:
        recorder_ = nullptr;
        break;
      case SimCommand::Kind::kInjectStall: {
        // A step that overruns: the ticks due meanwhile are skipped and counted as missed.
        const timespec stall{static_cast<time_t>(c->stall_ns / 1'000'000'000),
                             static_cast<long>(c->stall_ns % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, 0, &stall, nullptr);
        break;
      }
      case SimCommand::Kind::kInjectNaN: {
        // A numerical fault: the step's result is not finite, so the solver resets the body.
        BodyState& state = scene_->state();
        state.positions_m[state.positions_m.size() - 1] = std::numeric_limits<double>::quiet_NaN();
        break;
      }
    }
    // A stall's effect is in the ticks it made the loop miss, which are recorded.
    const bool recordable = c->kind != SimCommand::Kind::kStartRecording &&
                            c->kind != SimCommand::Kind::kStopRecording &&
                            c->kind != SimCommand::Kind::kInjectStall;
    if (recorder_ && recordable) {
      if (record_.command_count < TickRecord::kMaxCommands) {
        record_.commands[record_.command_count++] = {c->kind, c->serial};
      } else {
        metrics_->record_dropped.fetch_add(1, std::memory_order_relaxed);
      }
    }
    commands_applied_ = c->serial;
  }
}

void Simulation::RunTick(const TickSchedule::Tick& tick, int64_t start_ns) noexcept {
  bool reset_happened = false;
  record_.command_count = 0;
  record_.paused = paused_;
  ApplyCommands(&reset_happened);
  if (retiring_) retired_.TryPush(std::move(retiring_));  // or kept for the next tick

  // The newest pose of every probe slot.
  for (int i = 0; i < kMaxProbes; ++i) {
    if (slots_[i].Update()) {
      const ProbeInput& in = slots_[i].read_slot();
      if (in.session_id != inputs_[i].session_id) guards_[i] = ForceGuard(in.guard);
      inputs_[i] = in;
    }
    const ProbeInput& in = inputs_[i];
    ProbeDrive& d = drives_[i];
    d.active = in.session_id != 0 && in.pose_sequence != 0;
    d.tool = settings_.tool;
    d.position_m = in.position_m;
    d.orientation = in.orientation;
    d.velocity_m_per_s = in.velocity_m_per_s;
    d.coupling = in.coupling;
    d.grasp = in.grasp;
  }

  // The step with the proxies in contact (paused: the contact of the frozen body only).
  BodyState& state = scene_->state();
  bool solver_reset = false;
  if (paused_) {
    scene_->contact().Hold(drives_, state, results_);
  } else {
    const GroupedStepReport report = scene_->contact().Step(drives_, &state, results_);
    solver_reset = report.outcome == GroupedOutcome::kReset;
    metrics_->solver_iterations.store(report.bind_iterations, std::memory_order_relaxed);
    if (report.bind_iterations > metrics_->solver_iterations_max.load(std::memory_order_relaxed))
      metrics_->solver_iterations_max.store(report.bind_iterations, std::memory_order_relaxed);
    metrics_->interface_gap_m.store(report.gap_m, std::memory_order_relaxed);
    metrics_->rotation_spread_rad.store(scene_->solver().rotation_spread_rad(),
                                        std::memory_order_relaxed);
    metrics_->resets.store(scene_->solver().resets(), std::memory_order_relaxed);
  }

  TickOutput& out = outputs_.write_slot();
  out.tick = tick.index;
  out.scene = &scene_->model();
  out.frames = &scene_->frames();
  out.commands_applied = commands_applied_;
  out.paused = paused_;
  out.rotation_spread_rad = scene_->solver().rotation_spread_rad();
  ++ticks_run_;
  ticks_missed_ += tick.missed;
  out.ticks_run = ticks_run_;
  out.ticks_missed = ticks_missed_;
  // A body reset under a probe (command, scene swap, or the solver's own) can put it inside
  // the body: its force arms again.
  if (reset_happened || solver_reset) {
    ++body_resets_;
    for (ForceGuard& g : guards_) g.Disarm();
  }
  out.body_resets = body_resets_;
  GuardForces(tick, start_ns, solver_reset, reset_happened, &out);
  if (recorder_) Record(tick, start_ns, out);
  outputs_.Publish();

  if (tick.index % settings_.frame_every_ticks == 0) scene_->PublishSurface(tick.index);
  if (settings_.notify_fd >= 0) {
    const uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = write(settings_.notify_fd, &one, sizeof one);
  }
}

void Simulation::Record(const TickSchedule::Tick& tick, int64_t start_ns,
                        const TickOutput& out) noexcept {
  record_.tick = tick.index;
  record_.missed = tick.missed;
  record_.start_ns = start_ns;
  record_.probe_count = 0;
  for (int i = 0; i < kMaxProbes; ++i) {
    if (inputs_[i].session_id == 0) continue;
    ProbeRecord& p = record_.probes[record_.probe_count++];
    p.slot = static_cast<uint8_t>(i);
    p.input = inputs_[i];
    p.force_n = out.probes[i].force_n;
    p.flags = out.probes[i].flags;
  }
  if (!recorder_->Push(record_)) metrics_->record_dropped.fetch_add(1, std::memory_order_relaxed);
}

void Simulation::GuardForces(const TickSchedule::Tick& tick, int64_t start_ns, bool solver_reset,
                             bool reset_happened, TickOutput* out) noexcept {
  bool all_zero = true;
  for (int i = 0; i < kMaxProbes; ++i) {
    const ProbeInput& in = inputs_[i];
    ProbeOutput& p = out->probes[i];
    p.session_id = in.session_id;
    p.pose_sequence = in.pose_sequence;
    p.pose_received_ns = in.received_ns;
    p.position_m = in.position_m;
    p.orientation = in.orientation;
    const ProbeResult& contact = results_[i];
    p.contact = contact;
    p.flags = 0;
    p.force_n.setZero();
    p.torque_n_m.setZero();
    p.stiffness_n_per_m.setZero();
    if (in.session_id == 0) continue;
    ForceGuard& guard = guards_[i];
    const bool stale =
        in.pose_sequence == 0 || start_ns - in.received_ns > settings_.pose_timeout_ns;
    // The ticks the loop skipped first: a long stall resumes from a ramped-down force (and
    // slews back up) instead of a jump, and a ramp lasts as long whatever the load.
    guard.Skipped(tick.missed);
    if (shutting_down_) {
      p.force_n = guard.RampDown();
      p.flags |= Bit(wire::ContactFlags::RampingDown);
    } else if (stale || solver_reset) {
      // No fresh force: hold the last safe one briefly, then ramp it to zero.
      p.force_n = guard.Missed();
      p.flags |= Bit(wire::ContactFlags::RampingDown);
    } else {
      // No proxy while the tool is in the body: zero, and no arming until it is out.
      if (contact.waiting_for_clearance) guard.Disarm();
      p.force_n = guard.Fresh(contact.force_n);
      bool clamped = (p.force_n - contact.force_n).norm() > 1e-9 * (1.0 + contact.force_n.norm());
      if (!guard.armed()) {
        p.flags |= Bit(wire::ContactFlags::Arming);
      } else {
        // The local model scales with what the guard let through of the force.
        const double raw = contact.force_n.norm();
        const double scale = raw > 0 ? std::min(1.0, p.force_n.norm() / raw) : 1.0;
        p.torque_n_m = scale * contact.torque_n_m;
        p.stiffness_n_per_m =
            LimitStiffness(scale * contact.stiffness_n_per_m, in.max_stiffness_n_per_m, &clamped);
      }
      if (clamped) p.flags |= Bit(wire::ContactFlags::Clamped);
    }
    if (contact.contact_count > 0) p.flags |= Bit(wire::ContactFlags::InContact);
    if (contact.grasping) p.flags |= Bit(wire::ContactFlags::Grasping);
    if (paused_) p.flags |= Bit(wire::ContactFlags::Paused);
    if (reset_happened || solver_reset) p.flags |= Bit(wire::ContactFlags::ResetHappened);
    all_zero = all_zero && p.force_n.isZero(0.0);
  }
  if (shutting_down_ && all_zero) finished_ = true;
  out->shut_down = finished_;
}

}  // namespace hapfem::server
