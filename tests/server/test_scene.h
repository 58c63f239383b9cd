#pragma once
// The server tests' scene (test_scene_text.h), built.

#include <memory>

#include "server/scene_runtime.h"
#include "test_scene_text.h"

namespace hapfem::server::testing {

inline std::unique_ptr<SceneRuntime> SmallBeam(uint32_t mesh_version = 1) {
  return std::make_unique<SceneRuntime>(
      io::BuildScene(io::ParseSceneConfig(kSmallBeamScene, "small-beam", ".")), ContactSettings{},
      mesh_version);
}

}  // namespace hapfem::server::testing
