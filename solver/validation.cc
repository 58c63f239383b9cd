#include "solver/validation.h"

#include <cmath>
#include <sstream>

namespace hapfem {

void RequireValue(bool ok, const std::string& field, double value, const std::string& allowed) {
  if (ok && std::isfinite(value)) return;
  std::ostringstream msg;
  msg << field << " = " << value << ": must be " << allowed;
  throw ValidationError(field, msg.str());
}

}  // namespace hapfem
