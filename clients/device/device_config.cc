#include "clients/device/device_config.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "solver/io/config_table.h"
#include "solver/io/input_error.h"

namespace hapfem::client {
namespace {

using io::ConfigSection;

std::string Text(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

// A positive, finite factor (scale, force_scale).
void ReadFactor(ConfigSection& s, std::string_view key, double* out) {
  if (std::optional<double> v = s.Real(key)) {
    if (!(*v > 0) || !std::isfinite(*v)) s.FailValue(key, Text(*v), "a finite number > 0");
    *out = *v;
  }
}

void ReadMapping(ConfigSection& s, WorkspaceMapping* m) {
  ReadFactor(s, "scale", &m->scale);
  ReadFactor(s, "force_scale", &m->force_scale);
  if (std::optional<Eigen::Vector3d> offset = s.Vector3("offset_m")) m->offset_m = *offset;
  const std::optional<Eigen::Vector3d> axis = s.Vector3("rotation_axis");
  const std::optional<double> degrees = s.Real("rotation_deg");
  if (axis.has_value() != degrees.has_value())
    s.Fail(axis ? "rotation_axis" : "rotation_deg", "give rotation_axis and rotation_deg together");
  if (axis) {
    if (axis->norm() < 1e-9) s.Fail("rotation_axis", "must not be the zero vector");
    if (!std::isfinite(*degrees)) s.FailValue("rotation_deg", Text(*degrees), "finite");
    m->rotation = Eigen::AngleAxisd(*degrees * std::numbers::pi / 180.0, axis->normalized());
  }
  s.Finish();
}

void ReadButton(ConfigSection& s, std::string_view key, int* out) {
  if (std::optional<long long> b = s.Integer(key)) {
    if (*b < 0 || *b > 31) s.FailValue(key, std::to_string(*b), "a button number, 0 to 31");
    *out = static_cast<int>(*b);
  }
}

void ReadButtons(ConfigSection& s, WorkspaceMapping* m) {
  ReadButton(s, "clutch", &m->clutch_button);
  ReadButton(s, "grasp", &m->grasp_button);
  if (m->grasp_button >= 0 && m->grasp_button == m->clutch_button)
    s.Fail("grasp", "must not be the clutch button");
  s.Finish();
}

}  // namespace

WorkspaceMapping ParseDeviceConfig(std::string_view toml_text, const std::string& source) {
  io::ConfigDocument document(toml_text, source);
  ConfigSection root(&document);
  WorkspaceMapping m;
  if (std::optional<ConfigSection> s = root.Section("mapping")) ReadMapping(*s, &m);
  if (std::optional<ConfigSection> s = root.Section("buttons")) ReadButtons(*s, &m);
  root.Finish();
  return m;
}

WorkspaceMapping LoadDeviceConfig(const std::string& path) {
  return ParseDeviceConfig(io::ReadWholeFile(path, "device config", io::kMaxConfigFileBytes), path);
}

}  // namespace hapfem::client
