#include "test_key.h"

#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

namespace hapfem::reliability {

TestKeyFile::TestKeyFile() {
  if (sodium_init() < 0) return;
  randombytes_buf(key_.data(), key_.size());
  char pattern[] = "/tmp/hapfem-key-XXXXXX";
  directory_ = mkdtemp(pattern);
  path_ = directory_ / "hapfemd.key";
  std::string hex;
  for (uint8_t b : key_) {
    char digits[3];
    std::snprintf(digits, sizeof digits, "%02x", b);
    hex += digits;
  }
  std::ofstream(path_) << hex << "\n";
  chmod(path_.c_str(), 0600);
}

TestKeyFile::~TestKeyFile() {
  std::error_code ignored;
  std::filesystem::remove_all(directory_, ignored);
}

}  // namespace hapfem::reliability
