#pragma once
// hapfemd --replay: runs a recording (server/recording.fbs) through the same simulation
// without a network, as fast as it can or in real time, writes the forces (and optionally the
// body's state) and compares every force with the recorded one. The step is deterministic, so
// with the build that recorded it every force matches bit for bit.

#include <cstdint>
#include <filesystem>
#include <string>

namespace hapfem::server {

struct ReplayOptions {
  std::filesystem::path recording;
  std::filesystem::path forces_csv;  // "tick,slot,fx,fy,fz" per probe and tick; empty: none
  std::filesystem::path frames_dir;  // .vtu of the body every frames_every_ticks; empty: none
  int frames_every_ticks = 100;
  bool real_time = false;  // pace the ticks as recorded instead of as fast as possible
};

struct ReplayReport {
  int64_t ticks = 0;
  int64_t forces = 0;      // probe forces compared
  int64_t mismatches = 0;  // not bit-identical to the recorded force
  double max_difference_n = 0;
  std::string recorded_build;  // the recording's build fingerprint
  bool same_build = false;     // ... equal to this one's
};

/// @throws std::runtime_error (or io::InputError) naming the file and what is wrong.
ReplayReport Replay(const ReplayOptions& options);

}  // namespace hapfem::server
