#pragma once
// The one error type of hapfem_io: a file (mesh or config) that cannot be used. The message
// names the file, the line when known, and what was expected: "beam.msh:12: expected ...".

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hapfem::io {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "source:line: message", or "source: message" when line <= 0, kept to one line (OneLine).
[[noreturn]] void ThrowInputError(const std::string& source, int line, const std::string& message);

/// The largest files read (docs/CONFIG.md "Files"): checked before anything is read.
inline constexpr size_t kMaxConfigFileBytes = size_t{4} << 20;  // daemon configs, scene files
inline constexpr size_t kMaxMeshFileBytes = size_t{512} << 20;  // .node/.ele, .msh

/// The whole file, if it is a regular file of at most max_bytes. It is opened without blocking
/// (a FIFO or a device is refused at once, never waited on). @param what names it in errors
/// ("config file", "mesh file").
/// @throws InputError "path: cannot open <what> (why)", "path: is a folder, not a <what>",
///         "path: is not a regular file (a FIFO, socket or device), not a <what>", "path: is N
///         bytes, more than the M a <what> may have".
std::string ReadWholeFile(const std::filesystem::path& path, const std::string& what,
                          size_t max_bytes);

/// Text from a file, fit to quote in a one-line error: at most 40 characters (then "..."),
/// bytes outside printable ASCII as \xNN.
std::string Printable(std::string_view text);
/// A message kept to one line: control characters (a newline, a tab, ...) as \xNN.
std::string OneLine(std::string_view text);

}  // namespace hapfem::io
