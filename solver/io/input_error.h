#pragma once
// The one error type of hapfem_io: a file (mesh or config) that cannot be used. The message
// names the file, the line when known, and what was expected: "beam.msh:12: expected ...".

#include <stdexcept>
#include <string>

namespace hapfem::io {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "source:line: message", or "source: message" when line <= 0.
[[noreturn]] void ThrowInputError(const std::string& source, int line, const std::string& message);

}  // namespace hapfem::io
