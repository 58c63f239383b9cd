#pragma once
// A pre-shared key for the sealed-mode tests: random, written as 64 hex digits to a file only
// its owner may read (as the daemon requires), in a temporary folder removed with the object.

#include <filesystem>
#include <string>

#include "protocol/sealing.h"
#include "temp_file.h"

namespace hapfem::reliability {

class TestKeyFile {
 public:
  TestKeyFile();

  const protocol::Key& key() const { return key_; }
  const std::filesystem::path& path() const { return path_; }
  /// The daemon config's section naming the file.
  std::string ConfigSection() const {
    return "[security]\nkey_file = \"" + path_.string() + "\"\n";
  }

 private:
  protocol::Key key_{};
  testing::TempDir directory_;
  std::filesystem::path path_;
};

}  // namespace hapfem::reliability
