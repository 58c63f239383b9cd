#pragma once
// Isotropic linear-elastic material and Rayleigh damping.

#include <string>

namespace hapfem {

struct Material {
  double youngs_modulus_pa = 0.0;  // Pa, > 0 (no usable default: every scene sets it)
  double poisson_ratio = 0.0;      // dimensionless, in (-1, 0.5)
  double density_kg_per_m3 = 0.0;  // kg/m^3, > 0
};

/// Lame parameters, Pa.
struct LameParameters {
  double lambda_pa;
  double mu_pa;
};

/// Rayleigh damping C = alpha M + beta K.
struct RayleighDamping {
  double alpha_per_s = 0.0;  // 1/s, >= 0 (mass-proportional)
  double beta_s = 0.0;       // s, >= 0 (stiffness-proportional)
};

/// @throws ValidationError naming the field, its value and the allowed range
///         (NaN and infinities are rejected).
/// @param key names the material in errors: "material", or "material.region[1]" (its keys
///        follow: "material.youngs_modulus_pa").
void ValidateMaterial(const Material& material, const std::string& key = "material");
void ValidateDamping(const RayleighDamping& damping);

LameParameters ToLame(const Material& material);

}  // namespace hapfem
