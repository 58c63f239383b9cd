#include "server/scene_loader.h"

#include <exception>

#include "solver/io/input_error.h"

namespace hapfem::server {

SceneLoader::SceneLoader(std::filesystem::path directory, const ContactSettings& contact,
                         double tick_rate_hz)
    : directory_(std::move(directory)), contact_(contact), tick_rate_hz_(tick_rate_hz) {}

SceneLoader::~SceneLoader() {
  if (worker_.joinable()) worker_.join();
}

std::unique_ptr<SceneRuntime> SceneLoader::Build(io::SceneConfig config,
                                                 const ContactSettings& contact,
                                                 double tick_rate_hz, uint32_t mesh_version) {
  CheckSceneForDaemon(config, tick_rate_hz);
  return std::make_unique<SceneRuntime>(io::BuildScene(std::move(config)), contact, mesh_version);
}

std::string WithoutFolder(std::string text, const std::filesystem::path& folder) {
  const std::string prefix = (folder / "").string();
  for (size_t at = text.find(prefix); at != std::string::npos; at = text.find(prefix, at))
    text.erase(at, prefix.size());
  return text;
}

bool SceneLoader::Start(const std::string& file_name, uint32_t mesh_version, std::string* error) {
  if (std::optional<std::string> problem = FileNameProblem(file_name, "scene")) {
    *error = *problem;
    return false;
  }
  done_.store(false);
  worker_ = std::thread([this, path = directory_ / file_name, mesh_version] {
    try {
      result_ = Build(io::ReadSceneConfig(path), contact_, tick_rate_hz_, mesh_version);
    } catch (const std::exception& e) {
      error_ = WithoutFolder(e.what(), directory_);
    }
    done_.store(true, std::memory_order_release);
  });
  return true;
}

bool SceneLoader::Poll(std::unique_ptr<SceneRuntime>* scene, std::string* error) {
  if (!busy() || !done_.load(std::memory_order_acquire)) return false;
  worker_.join();
  *scene = std::move(result_);
  *error = std::move(error_);
  error_.clear();
  return true;
}

}  // namespace hapfem::server
