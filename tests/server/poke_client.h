#pragma once
// A scripted poke of a beam (tests and scripts/record-poke.sh): a haptic session holds the
// probe 2 mm above the top face (at rest) at x = `x_m` while the beam settles, moves it down to
// `depth_m` below that face, holds, and withdraws, one pose per millisecond, then says goodbye.
// The defaults poke the default beam (configs/default.toml) near its clamp, where it sags about
// 7 mm under its weight.

#include <cstdint>

namespace hapfem::server::testing {

struct PokeSettings {
  double x_m = 0.1;                                    // along the beam
  double surface_z_m = 0.05;                           // the top face at rest
  double radius_m = 0.02;                              // the daemon's probe radius
  double depth_m = 0.02;                               // below the face at rest
  int settle_ms = 1000, ramp_ms = 500, hold_ms = 300;  // wait, down, hold, then up
};

/// @returns the contact models received (0 if the handshake failed).
int64_t Poke(uint16_t port, const PokeSettings& settings);

}  // namespace hapfem::server::testing
