// libFuzzer target: the daemon's config parser (its sections and the scene's, docs/CONFIG.md).
// Any text must parse or be refused with an InputError or ValidationError whose message is one
// non-empty line naming the file, never a crash or another exception. Paths in it resolve
// against a folder that does not exist, so nothing is read or written.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "server/daemon_config.h"
#include "solver/io/input_error.h"
#include "solver/validation.h"

namespace {

void CheckMessage(const char* what) {
  const std::string_view m(what);
  if (m.empty() || m.find('\n') != std::string_view::npos || m.rfind("fuzz.toml", 0) != 0)
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    hapfem::server::ParseDaemonConfig(text, "fuzz.toml", "/nonexistent/hapfem-fuzz");
  } catch (const hapfem::io::InputError& e) {
    CheckMessage(e.what());
  } catch (const hapfem::ValidationError& e) {
    CheckMessage(e.what());
  }
  return 0;
}
