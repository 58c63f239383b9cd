#pragma once
// hapfem-device's device config (--device-config FILE, TOML; docs/CLIENTS.md, "A device's
// workspace"): where the device's workspace sits in the scene and which button clutches.
//   [mapping]
//   scale = 2.0                      # world metres per device metre
//   offset_m = [0.1, 0.0, 0.08]      # the device frame's origin in the world
//   rotation_axis = [0.0, 0.0, 1.0]  # device frame -> world: this rotation
//   rotation_deg = 90.0
//   force_scale = 1.0                # device newtons per world newton
//   [buttons]
//   clutch = 1                       # held: the device moves, the probe stays (indexing)
//   grasp = 0                        # held: the tool holds the surface under it

#include <string>
#include <string_view>

#include "clients/mapped_device.h"

namespace hapfem::client {

/// @throws io::InputError "source:line: <key> = <value>: must be ..." for a bad value, an
///         unknown key or a TOML syntax error.
WorkspaceMapping ParseDeviceConfig(std::string_view toml_text, const std::string& source);

/// The file at `path`. @throws io::InputError naming it when it cannot be read or is bad.
WorkspaceMapping LoadDeviceConfig(const std::string& path);

}  // namespace hapfem::client
