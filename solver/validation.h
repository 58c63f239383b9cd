#pragma once
// Errors for invalid parameters. Each names the parameter by its documented key (the same
// dotted name the scene config uses, e.g. "material.youngs_modulus_pa"), so that a config
// reader can point at the line that set it.

#include <stdexcept>
#include <string>

namespace hapfem {

class ValidationError : public std::invalid_argument {
 public:
  /// @param field documented key of the parameter, e.g. "material.poisson_ratio".
  /// @param message what is wrong, starting with the field, e.g. "x = -3: must be > 0".
  ValidationError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Throws ValidationError "<field> = <value>: must be <allowed>" unless `ok` holds and `value`
/// is finite. Write `ok` so that NaN fails it (`x > 0`, not `!(x <= 0)`).
void RequireValue(bool ok, const std::string& field, double value, const std::string& allowed);

}  // namespace hapfem
