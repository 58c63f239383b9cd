#include "clients/device/device_config.h"

#include <numbers>

#include <gtest/gtest.h>

#include "solver/io/input_error.h"

namespace hapfem::client {
namespace {

TEST(DeviceConfigTest, ReadsTheMappingAndTheClutchButton) {
  const WorkspaceMapping m = ParseDeviceConfig(R"(
[mapping]
scale = 2.0
offset_m = [0.1, 0.0, 0.08]
rotation_axis = [0.0, 0.0, 2.0]
rotation_deg = 90.0
force_scale = 0.5
[buttons]
clutch = 1
grasp = 0
)",
                                               "touch.toml");
  EXPECT_EQ(m.scale, 2.0);
  EXPECT_EQ(m.force_scale, 0.5);
  EXPECT_EQ(m.offset_m, Eigen::Vector3d(0.1, 0.0, 0.08));
  EXPECT_TRUE(m.rotation.isApprox(
      Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()))));
  EXPECT_EQ(m.clutch_button, 1);
  EXPECT_EQ(m.grasp_button, 0);
  // Nothing given: the device's frame is the world's, no clutch.
  const WorkspaceMapping none = ParseDeviceConfig("", "empty.toml");
  EXPECT_EQ(none.scale, 1.0);
  EXPECT_TRUE(none.offset_m.isZero());
  EXPECT_EQ(none.clutch_button, -1);
}

// The shipped configs: a Touch's stylus up and an omega's handle to the right, over the beam.
TEST(DeviceConfigTest, TheShippedConfigsPutTheDevicesOverTheDefaultBeam) {
  const WorkspaceMapping touch = LoadDeviceConfig(HAPFEM_DEVICE_CONFIGS "/touch.toml");
  const WorkspaceMapping omega = LoadDeviceConfig(HAPFEM_DEVICE_CONFIGS "/omega.toml");
  EXPECT_TRUE((touch.rotation * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((touch.rotation * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((omega.rotation * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((omega.rotation * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));
  for (const WorkspaceMapping& m : {touch, omega}) {
    EXPECT_EQ(m.offset_m, Eigen::Vector3d(0.2, 0.0, 0.08));  // above the beam's top (z 0.05)
    EXPECT_GE(m.clutch_button, 0);
  }
}

// Each bad file is one error naming the file, the line and the key.
TEST(DeviceConfigTest, BadValuesAreNamedWithTheirFileLineAndKey) {
  const struct {
    const char* text;
    const char* says;
  } cases[] = {
      {"[mapping]\nscale = 0.0\n", "device.toml:2: mapping.scale = 0: must be a finite number > 0"},
      {"[mapping]\nforce_scale = -1\n", "mapping.force_scale = -1: must be a finite number > 0"},
      {"[mapping]\nrotation_deg = 30.0\n", "give rotation_axis and rotation_deg together"},
      {"[mapping]\nrotation_axis = [0, 0, 0]\nrotation_deg = 30.0\n",
       "mapping.rotation_axis: must not be the zero vector"},
      {"[mapping]\noffset_m = [1, 2]\n", "mapping.offset_m: expected an array of 3 numbers"},
      {"[mapping]\nscal = 2.0\n", "unknown key"},
      {"[buttons]\nclutch = 32\n", "buttons.clutch = 32: must be a button number, 0 to 31"},
      {"[buttons]\ngrab = 0\n", "unknown key"},
      {"[buttons]\nclutch = 1\ngrasp = 1\n", "buttons.grasp: must not be the clutch button"},
      {"[buttons]\ngrasp = -1\n", "buttons.grasp = -1: must be a button number, 0 to 31"},
      {"[mapping\n", "device.toml:1:"},
  };
  for (const auto& c : cases) {
    try {
      ParseDeviceConfig(c.text, "device.toml");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos)
          << e.what() << "\nexpected: " << c.says;
    }
  }
  EXPECT_THROW(LoadDeviceConfig("/nonexistent/touch.toml"), io::InputError);
}

}  // namespace
}  // namespace hapfem::client
