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

/// "source:line: message", or "source: message" when line <= 0.
[[noreturn]] void ThrowInputError(const std::string& source, int line, const std::string& message);

/// The whole file. @param what names it in errors ("config file", "mesh file").
/// @throws InputError "path: cannot open <what>" (also for a folder: "path: is a folder, not a
///         <what>").
std::string ReadWholeFile(const std::filesystem::path& path, const std::string& what);

/// Text from a file, fit to quote in a one-line error: at most 40 characters (then "..."),
/// bytes outside printable ASCII as \xNN.
std::string Printable(std::string_view text);
/// A message kept to one line: control characters (a newline, a tab, ...) as \xNN.
std::string OneLine(std::string_view text);

}  // namespace hapfem::io
