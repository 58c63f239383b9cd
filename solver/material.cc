#include "solver/material.h"

#include "solver/validation.h"

namespace hapfem {

void ValidateMaterial(const Material& m, const std::string& key) {
  RequireValue(m.youngs_modulus_pa > 0, key + ".youngs_modulus_pa", m.youngs_modulus_pa, "> 0");
  RequireValue(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5, key + ".poisson_ratio",
               m.poisson_ratio, "in (-1, 0.5)");
  RequireValue(m.density_kg_per_m3 > 0, key + ".density_kg_per_m3", m.density_kg_per_m3, "> 0");
}

void ValidateDamping(const RayleighDamping& d) {
  RequireValue(d.alpha_per_s >= 0, "damping.alpha_per_s", d.alpha_per_s, ">= 0");
  RequireValue(d.beta_s >= 0, "damping.beta_s", d.beta_s, ">= 0");
}

LameParameters ToLame(const Material& m) {
  const double e = m.youngs_modulus_pa, nu = m.poisson_ratio;
  return {e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu))};
}

}  // namespace hapfem
