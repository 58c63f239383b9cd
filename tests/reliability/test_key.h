#pragma once
// A pre-shared key for the sealed-mode tests: random, written as 64 hex digits to a file only
// its owner may read (as the daemon requires), removed with the object.

#include <filesystem>
#include <string>

#include "protocol/sealing.h"

namespace hapfem::reliability {

class TestKeyFile {
 public:
  TestKeyFile();
  ~TestKeyFile();
  TestKeyFile(const TestKeyFile&) = delete;
  TestKeyFile& operator=(const TestKeyFile&) = delete;

  const protocol::Key& key() const { return key_; }
  const std::filesystem::path& path() const { return path_; }
  /// The daemon config's section naming the file.
  std::string ConfigSection() const {
    return "[security]\nkey_file = \"" + path_.string() + "\"\n";
  }

 private:
  protocol::Key key_{};
  std::filesystem::path directory_, path_;
};

}  // namespace hapfem::reliability
