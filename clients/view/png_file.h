#pragma once
// PNG files of the viewer's screenshots (libpng).

#include <cstdint>
#include <string>
#include <vector>

namespace hapfem::client {

/// Writes 8-bit RGB pixels, rows top first. @returns false (and *error says why) on failure.
bool WritePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
              std::string* error);

}  // namespace hapfem::client
