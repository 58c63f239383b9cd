#include "clients/device/plugin_device.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace hapfem::client {
namespace {

// Where libhapfem-device-<name>.so may be, in the order tried.
std::vector<std::filesystem::path> PluginFolders() {
  std::vector<std::filesystem::path> folders;
  if (const char* path = std::getenv("HAPFEM_DEVICE_PLUGIN_PATH")) {
    std::stringstream list(path);
    for (std::string folder; std::getline(list, folder, ':');)
      if (!folder.empty()) folders.emplace_back(folder);
  }
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    folders.push_back(self.parent_path());
    folders.push_back(self.parent_path() / HAPFEM_DEVICE_PLUGINS_FROM_BIN);
  }
  return folders;
}

}  // namespace

PluginDevice::PluginDevice(const std::string& name, const std::string& options) : name_(name) {
  const std::string file = "libhapfem-device-" + name + ".so";
  std::string tried;
  for (const std::filesystem::path& folder : PluginFolders()) {
    const std::filesystem::path candidate = folder / file;
    if (!std::filesystem::exists(candidate)) continue;
    library_ = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (library_ == nullptr)
      throw std::runtime_error("--device " + name + ": " + candidate.string() +
                               " does not load: " + dlerror());
    break;
  }
  if (library_ == nullptr) {
    throw std::runtime_error("--device " + name + ": no " + file +
                             " beside hapfem-device, in the installed plugin folder or in "
                             "$HAPFEM_DEVICE_PLUGIN_PATH");
  }
  const auto entry =
      reinterpret_cast<hapfem_device_plugin_entry_fn>(dlsym(library_, HAPFEM_DEVICE_PLUGIN_ENTRY));
  plugin_ = entry != nullptr ? entry() : nullptr;
  if (plugin_ == nullptr || plugin_->abi_version != HAPFEM_DEVICE_PLUGIN_ABI ||
      plugin_->struct_size < sizeof(hapfem_device_plugin)) {
    dlclose(library_);
    throw std::runtime_error("--device " + name + ": " + file + " is no hapfem device plugin of " +
                             "ABI " + std::to_string(HAPFEM_DEVICE_PLUGIN_ABI));
  }
  char error[256] = "";
  device_ = plugin_->open(options.c_str(), error, sizeof error);
  if (device_ == nullptr) {
    dlclose(library_);
    throw std::runtime_error("--device " + name + ": " + (error[0] ? error : "cannot open"));
  }
  hapfem_device_limits limits{};
  plugin_->limits(device_, &limits);
  limits.name[sizeof limits.name - 1] = '\0';
  info_ = {limits.name, limits.max_force_n, limits.max_stiffness_n_per_m,
           limits.max_damping_n_s_per_m};
}

PluginDevice::~PluginDevice() {
  plugin_->close(device_);
  dlclose(library_);
}

DeviceState PluginDevice::Read() {
  hapfem_device_state s{};
  if (!ok()) return last_;
  if (plugin_->read(device_, &s) != HAPFEM_DEVICE_OK) {
    error_ = name_ + ": " + plugin_->last_error(device_);
    return last_;
  }
  last_.position_m = Eigen::Vector3d(s.position_m[0], s.position_m[1], s.position_m[2]);
  last_.velocity_m_per_s =
      Eigen::Vector3d(s.velocity_m_per_s[0], s.velocity_m_per_s[1], s.velocity_m_per_s[2]);
  last_.orientation =
      Eigen::Quaterniond(s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]);
  last_.buttons = s.buttons;
  return last_;
}

void PluginDevice::Command(const Eigen::Vector3d& force_n) {
  if (!ok()) return;
  const double torque[3] = {0, 0, 0};
  if (plugin_->write(device_, force_n.data(), torque) != HAPFEM_DEVICE_OK)
    error_ = name_ + ": " + plugin_->last_error(device_);
}

bool PluginDevice::SimulateHand(const Eigen::Vector3d& target_m) {
  return plugin_->simulate_hand != nullptr &&
         plugin_->simulate_hand(device_, target_m.data()) == HAPFEM_DEVICE_OK;
}

std::optional<double> PluginDevice::work_j() const {
  if (plugin_->work_j == nullptr) return std::nullopt;
  return plugin_->work_j(device_);
}

}  // namespace hapfem::client
