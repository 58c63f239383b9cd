#include "test_key.h"

#include <sodium.h>
#include <sys/stat.h>

namespace hapfem::reliability {

TestKeyFile::TestKeyFile() {
  if (sodium_init() < 0) return;
  randombytes_buf(key_.data(), key_.size());
  char hex[2 * sizeof(protocol::Key) + 1];
  sodium_bin2hex(hex, sizeof hex, key_.data(), key_.size());
  path_ = directory_.Write("hapfemd.key", std::string(hex) + "\n");
  chmod(path_.c_str(), 0600);
}

}  // namespace hapfem::reliability
