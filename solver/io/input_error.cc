#include "solver/io/input_error.h"

namespace hapfem::io {

void ThrowInputError(const std::string& source, int line, const std::string& message) {
  if (line > 0) throw InputError(source + ":" + std::to_string(line) + ": " + message);
  throw InputError(source + ": " + message);
}

}  // namespace hapfem::io
