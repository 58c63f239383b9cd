#include "solver/io/input_error.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

namespace hapfem::io {

void ThrowInputError(const std::string& source, int line, const std::string& message) {
  if (line > 0) throw InputError(source + ":" + std::to_string(line) + ": " + message);
  throw InputError(source + ": " + message);
}

std::string ReadWholeFile(const std::filesystem::path& path, const std::string& what) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    ThrowInputError(path.string(), 0, "is a folder, not a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path.string(), 0, "cannot open " + what);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

namespace {

void AppendEscaped(unsigned char c, std::string* out) {
  char escaped[5];
  std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
  *out += escaped;
}

}  // namespace

std::string OneLine(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      AppendEscaped(c, &out);
    } else {
      out += ch;
    }
  }
  return out;
}

std::string Printable(std::string_view text) {
  constexpr size_t kMaxShown = 40;
  std::string out;
  for (size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      AppendEscaped(c, &out);
    }
  }
  if (text.size() > kMaxShown) out += "...";
  return out;
}

}  // namespace hapfem::io
