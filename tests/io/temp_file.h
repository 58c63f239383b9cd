#pragma once
// Files written by a test into a fresh temporary folder, removed with the object.

#include <filesystem>
#include <string>

namespace hapfem::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  /// Writes `content` to `name` inside the folder and returns its path.
  std::filesystem::path Write(const std::string& name, const std::string& content) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace hapfem::testing
