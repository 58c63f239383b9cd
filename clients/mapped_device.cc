#include "clients/mapped_device.h"

namespace hapfem::client {

MappedDevice::MappedDevice(HapticDevice* device, const WorkspaceMapping& mapping)
    : device_(device), mapping_(mapping) {
  mapping_.rotation.normalize();
}

DeviceInfo MappedDevice::info() const {
  DeviceInfo i = device_->info();
  const double motion = mapping_.force_scale * mapping_.scale;
  i.max_force_n /= mapping_.force_scale;
  i.max_stiffness_n_per_m /= motion;
  i.max_damping_n_s_per_m /= motion;
  return i;
}

Eigen::Vector3d MappedDevice::ToWorld(const Eigen::Vector3d& device_m) const {
  return mapping_.offset_m + mapping_.scale * (mapping_.rotation * device_m);
}

Eigen::Vector3d MappedDevice::ToDevice(const Eigen::Vector3d& world_m) const {
  return mapping_.rotation.conjugate() * ((world_m - mapping_.offset_m) / mapping_.scale);
}

DeviceState MappedDevice::Read() {
  DeviceState s = device_->Read();
  const bool held = s.Holds(mapping_.clutch_button);
  // Pressed: the probe stays where the last tick left it (held from the start: where it is).
  if (held && !clutched_) held_m_ = has_read_ ? last_.position_m : ToWorld(s.position_m);
  has_read_ = true;
  if (!held && clutched_) {
    // Released: the probe goes on from where it was held, the device from where it is now.
    mapping_.offset_m = held_m_ - mapping_.scale * (mapping_.rotation * s.position_m);
  }
  clutched_ = held;
  DeviceState w;
  w.position_m = clutched_ ? held_m_ : ToWorld(s.position_m);
  w.velocity_m_per_s =
      clutched_ ? Eigen::Vector3d::Zero()
                : Eigen::Vector3d(mapping_.scale * (mapping_.rotation * s.velocity_m_per_s));
  w.orientation = mapping_.rotation * s.orientation;
  w.buttons = s.buttons;
  return last_ = w;
}

void MappedDevice::Command(const Eigen::Vector3d& force_n) {
  device_->Command(clutched_ ? Eigen::Vector3d::Zero()
                             : Eigen::Vector3d(mapping_.force_scale *
                                               (mapping_.rotation.conjugate() * force_n)));
}

}  // namespace hapfem::client
