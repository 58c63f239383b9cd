#pragma once
// What the fake SDKs' simulated devices (fake_dhd.cc, fake_hd.cc) share: the servo period each
// force write acts for, and the hand that holds them, hapfem-device's default
// (client::DeviceHandPoke), so that a fake device's run feels what a sim-touch run feels.

#include "clients/probe_motion.h"

namespace hapfem::testing {

inline constexpr double kFakeServoPeriodS = 1e-3;

}  // namespace hapfem::testing
