#include "server/rotation_spread_watch.h"

#include <cstdio>

namespace hapfem::server {
namespace {
constexpr double kBackWithinFraction = 0.9;
}

std::optional<RotationSpreadWatch::Crossing> RotationSpreadWatch::Update(double spread_rad,
                                                                         double tolerance_rad,
                                                                         int groups) {
  char line[320];
  if (!above_ && spread_rad > tolerance_rad) {
    above_ = true;
    std::snprintf(line, sizeof line,
                  "rotation spread %.3g rad exceeds groups.rotation_tolerance_rad = %.3g: the body "
                  "deforms beyond what its %d groups represent (a false stretch of about %.2g %%); "
                  "more groups make it accurate again (docs/SOLVER.md, \"Group count\")",
                  spread_rad, tolerance_rad, groups, 50 * spread_rad * spread_rad);
    return Crossing{true, line};
  }
  if (above_ && spread_rad < kBackWithinFraction * tolerance_rad) {
    above_ = false;
    std::snprintf(line, sizeof line,
                  "rotation spread %.3g rad is back within groups.rotation_tolerance_rad = %.3g",
                  spread_rad, tolerance_rad);
    return Crossing{false, line};
  }
  return std::nullopt;
}

}  // namespace hapfem::server
