#include "clients/mapped_device.h"

#include <numbers>

#include <gtest/gtest.h>

namespace hapfem::client {
namespace {

// A device whose state the test sets and whose last commanded force it reads.
class ScriptedDevice final : public HapticDevice {
 public:
  DeviceInfo info() const override { return {"scripted", 12.0, 5000.0, 20.0}; }
  DeviceState Read() override { return state; }
  void Command(const Eigen::Vector3d& force_n) override { commanded_n = force_n; }
  DeviceState state;
  Eigen::Vector3d commanded_n = Eigen::Vector3d::Constant(NAN);
};

// Scale 2, the device's x along the world's y (90 degrees about z), its origin at the centre
// of the scene's beam, button 1 clutching.
WorkspaceMapping Mapping() {
  WorkspaceMapping m;
  m.scale = 2.0;
  m.offset_m = Eigen::Vector3d(0.1, 0.0, 0.08);
  m.rotation = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ());
  m.force_scale = 0.5;
  m.clutch_button = 1;
  return m;
}

TEST(MappedDeviceTest, ATenMillimetreDeviceMoveAtScaleTwoIsATwentyMillimetreProbeMove) {
  ScriptedDevice device;
  MappedDevice mapped(&device, Mapping());
  EXPECT_TRUE(mapped.Read().position_m.isApprox(Eigen::Vector3d(0.1, 0.0, 0.08)));
  device.state.position_m = Eigen::Vector3d(0.01, 0, 0);  // 10 mm along the device's x
  device.state.velocity_m_per_s = Eigen::Vector3d(0.1, 0, 0);
  const DeviceState w = mapped.Read();
  EXPECT_NEAR((w.position_m - Eigen::Vector3d(0.1, 0.02, 0.08)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((w.velocity_m_per_s - Eigen::Vector3d(0, 0.2, 0)).norm(), 0.0, 1e-15);
  // The device's orientation turned into the world's.
  EXPECT_TRUE(w.orientation.isApprox(Mapping().rotation));
  // And back: a world point in the device's frame (where a simulated hand aims).
  EXPECT_NEAR((mapped.ToDevice(w.position_m) - device.state.position_m).norm(), 0.0, 1e-15);
}

TEST(MappedDeviceTest, AClutchedMoveMovesNothingAndThenTheProbeGoesOnFromWhereItStayed) {
  ScriptedDevice device;
  MappedDevice mapped(&device, Mapping());
  device.state.position_m = Eigen::Vector3d(0.01, 0, 0);
  const Eigen::Vector3d before = mapped.Read().position_m;
  device.state.buttons = 1u << 1;  // clutch held: the device moves 30 mm along its z
  device.state.position_m = Eigen::Vector3d(0.01, 0, 0.03);
  const DeviceState held = mapped.Read();
  EXPECT_TRUE(mapped.clutched());
  EXPECT_EQ(held.position_m, before);
  EXPECT_TRUE(held.velocity_m_per_s.isZero());
  mapped.Command(Eigen::Vector3d(0, 0, 3.0));
  EXPECT_TRUE(device.commanded_n.isZero());  // the device is free while clutched
  device.state.buttons = 0;                  // released where it is, then 10 mm along its x
  EXPECT_NEAR((mapped.Read().position_m - before).norm(), 0.0, 1e-15);
  device.state.position_m += Eigen::Vector3d(0.01, 0, 0);
  EXPECT_NEAR((mapped.Read().position_m - (before + Eigen::Vector3d(0, 0.02, 0))).norm(), 0.0,
              1e-15);
  // Another button does not clutch.
  device.state.buttons = 1u << 0;
  device.state.position_m += Eigen::Vector3d(0.01, 0, 0);
  EXPECT_NEAR((mapped.Read().position_m - (before + Eigen::Vector3d(0, 0.04, 0))).norm(), 0.0,
              1e-15);
}

TEST(MappedDeviceTest, ForcesComeBackRotatedIntoTheDeviceFrameAndScaled) {
  ScriptedDevice device;
  MappedDevice mapped(&device, Mapping());
  mapped.Read();
  mapped.Command(Eigen::Vector3d(0, 2.0, 1.0));  // world y is the device's x
  EXPECT_NEAR((device.commanded_n - Eigen::Vector3d(1.0, 0, 0.5)).norm(), 0.0, 1e-15);
  // The limits in world units: what reaches the device stays within its own.
  const DeviceInfo info = mapped.info();
  EXPECT_DOUBLE_EQ(info.max_force_n, 12.0 / 0.5);
  EXPECT_DOUBLE_EQ(info.max_stiffness_n_per_m, 5000.0 / (0.5 * 2.0));
  EXPECT_DOUBLE_EQ(info.max_damping_n_s_per_m, 20.0 / (0.5 * 2.0));
}

}  // namespace
}  // namespace hapfem::client
