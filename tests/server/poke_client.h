#pragma once
// A scripted poke of a beam (tests and scripts/record-poke.sh): a haptic session holds the
// probe 2 mm above the top face (at rest) at x = `x_m` while the beam settles, moves it down to
// `depth_m` below that face, holds, and withdraws, one pose per millisecond, then says goodbye.
// The defaults poke the default beam (configs/default.toml) near its clamp, where it sags about
// 7 mm under its weight.

#include <cstdint>
#include <vector>

namespace hapfem::server::testing {

struct PokeSettings {
  double x_m = 0.1;                                    // along the beam
  double surface_z_m = 0.05;                           // the top face at rest
  double radius_m = 0.02;                              // the daemon's probe radius
  double depth_m = 0.02;                               // below the face at rest
  int settle_ms = 1000, ramp_ms = 500, hold_ms = 300;  // wait, down, hold, then up
};

struct PokeResult {
  int64_t models = 0;  // contact models received (0 if the handshake failed)
  // Per pose: from sending it to receiving the first contact model computed at it (the model
  // echoes the pose's sequence), ns; poses no model answered are left out.
  std::vector<int64_t> latencies_ns;
};

PokeResult Poke(uint16_t port, const PokeSettings& settings);

}  // namespace hapfem::server::testing
