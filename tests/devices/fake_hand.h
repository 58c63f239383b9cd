#pragma once
// What the fake SDKs' simulated devices (fake_dhd.cc, fake_hd.cc) share: the servo period each
// force write acts for, the buttons held, and the hand that holds them, hapfem-device's default
// (client::DeviceHandPoke), so that a fake device's run feels what a sim-touch run feels.

#include <cstdlib>

#include "clients/probe_motion.h"

namespace hapfem::testing {

inline constexpr double kFakeServoPeriodS = 1e-3;

/// The buttons a fake's environment variable `name` holds down (a bit mask; none if unset).
inline int HeldButtons(const char* name) {
  const char* mask = std::getenv(name);
  return mask != nullptr ? std::atoi(mask) : 0;
}

}  // namespace hapfem::testing
