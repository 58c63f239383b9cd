#include "solver/io/input_error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace hapfem::io {

void ThrowInputError(const std::string& source, int line, const std::string& message) {
  // One line, whatever the message quotes (a TOML string may hold a newline): logs and the
  // callers' checks read an error as one line.
  if (line > 0) throw InputError(OneLine(source + ":" + std::to_string(line) + ": " + message));
  throw InputError(OneLine(source + ": " + message));
}

std::string ReadWholeFile(const std::filesystem::path& path, const std::string& what,
                          size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    ThrowInputError(path.string(), 0, "cannot open " + what + " (" + std::strerror(errno) + ")");
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ThrowInputError(path.string(), 0, "cannot open " + what + " (" + std::strerror(errno) + ")");
  }
  if (S_ISDIR(st.st_mode)) ThrowInputError(path.string(), 0, "is a folder, not a " + what);
  if (!S_ISREG(st.st_mode)) {
    ThrowInputError(path.string(), 0,
                    "is not a regular file (a FIFO, socket or device), not a " + what);
  }
  const auto too_large = [&](uint64_t bytes) {
    ThrowInputError(path.string(), 0,
                    "is " + std::to_string(bytes) + " bytes, more than the " +
                        std::to_string(max_bytes) + " a " + what + " may have");
  };
  if (static_cast<uint64_t>(st.st_size) > max_bytes) too_large(static_cast<uint64_t>(st.st_size));
  std::string text(static_cast<size_t>(st.st_size), '\0');
  size_t have = 0;
  for (;;) {  // (a file growing while it is read is read up to the limit)
    if (have == text.size()) {
      if (text.size() > max_bytes) too_large(text.size());
      text.resize(std::min(max_bytes + 1, std::max<size_t>(2 * text.size(), 4096)));
    }
    const ssize_t n = ::read(fd, text.data() + have, text.size() - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      ThrowInputError(path.string(), 0, "cannot read " + what + " (" + std::strerror(errno) + ")");
    if (n == 0) break;
    have += static_cast<size_t>(n);
  }
  if (have > max_bytes) too_large(have);
  text.resize(have);
  return text;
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
