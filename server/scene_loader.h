#pragma once
// Loads a scene file for the LoadScene command on a thread of its own, so that the simulation
// keeps its rhythm and the network thread keeps serving while the mesh is built and the group
// systems are factored. One load at a time. Network thread only (the worker is internal).

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "server/daemon_config.h"
#include "server/scene_runtime.h"

namespace hapfem::server {

/// `text` with every "folder/" taken out: what a client is told names files, not the server's
/// folders (docs/OPERATIONS.md).
std::string WithoutFolder(std::string text, const std::filesystem::path& folder);

class SceneLoader {
 public:
  SceneLoader(std::filesystem::path directory, const ContactSettings& contact, double tick_rate_hz);
  ~SceneLoader();  // waits for a load in progress

  /// Starts loading `file_name` (a plain name in the scene directory). Not while busy().
  /// @returns false with *error set if the name is not allowed.
  bool Start(const std::string& file_name, uint32_t mesh_version, std::string* error);
  bool busy() const { return worker_.joinable(); }
  /// When the load has finished: true, with *scene set, or *error (the file's message, with
  /// the scene folder taken out of it).
  bool Poll(std::unique_ptr<SceneRuntime>* scene, std::string* error);

  /// A scene as loaded at start-up or by a command (same rules: CheckSceneForDaemon).
  /// @throws io::InputError.
  static std::unique_ptr<SceneRuntime> Build(io::SceneConfig config, const ContactSettings& contact,
                                             double tick_rate_hz, uint32_t mesh_version);

 private:
  std::filesystem::path directory_;
  ContactSettings contact_;
  double tick_rate_hz_;
  std::thread worker_;
  std::atomic<bool> done_{false};
  std::unique_ptr<SceneRuntime> result_;  // written by the worker before done_
  std::string error_;
};

}  // namespace hapfem::server
