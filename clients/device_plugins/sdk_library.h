#pragma once
// A vendor SDK's shared library, opened by a device plugin at run time (dlopen) so that
// nothing of the SDK is needed to build hapfem, and its entry points resolved by name.

#include <dlfcn.h>

#include <string>

namespace hapfem::device_plugins {

/// Resolves `symbol` in `library` into *out; on failure names it in *missing.
template <typename F>
bool Resolve(void* library, const char* symbol, F* out, std::string* missing) {
  *out = reinterpret_cast<F>(dlsym(library, symbol));
  if (*out == nullptr) *missing = symbol;
  return *out != nullptr;
}

/// Opens `file` (found on the loader's path); on failure nullptr and, in *error, one line
/// naming it and where it comes from (`install`).
inline void* OpenSdk(const char* plugin, const char* file, const char* install,
                     std::string* error) {
  void* library = dlopen(file, RTLD_NOW | RTLD_LOCAL);
  if (library == nullptr)
    *error = std::string(plugin) + ": " + file + " not found: " + install + " (" + dlerror() + ")";
  return library;
}

}  // namespace hapfem::device_plugins
