#include "solver/experiments/elastica.h"

#include <cmath>

namespace hapfem::experiments {
namespace {

// RK4 steps over the length: the error of a shot is ~1e-14 at 2000 steps for k <= 10.
constexpr int kSteps = 2000;
// Bisection halvings of the interval [-k/2, 0]: 2^-60 of it, below double round-off.
constexpr int kBisections = 60;

struct Shot {
  double end_slope_rate;  // theta'(1): zero for the true start slope
  ElasticaTip tip;
};

// Integrates theta'' = k (1 - sigma) cos theta from theta(0) = 0, theta'(0) = start_rate, with the
// tip's position x = int cos theta, z = int sin theta carried along.
Shot Shoot(double k, double start_rate) {
  struct State {
    double theta, rate, x, z;
  };
  const auto derivative = [k](double sigma, const State& y) {
    return State{y.rate, k * (1.0 - sigma) * std::cos(y.theta), std::cos(y.theta),
                 std::sin(y.theta)};
  };
  const auto add = [](const State& y, double h, const State& d) {
    return State{y.theta + h * d.theta, y.rate + h * d.rate, y.x + h * d.x, y.z + h * d.z};
  };
  State y{0.0, start_rate, 0.0, 0.0};
  const double h = 1.0 / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const double sigma = i * h;
    const State k1 = derivative(sigma, y);
    const State k2 = derivative(sigma + h / 2, add(y, h / 2, k1));
    const State k3 = derivative(sigma + h / 2, add(y, h / 2, k2));
    const State k4 = derivative(sigma + h, add(y, h, k3));
    y = State{y.theta + h / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta),
              y.rate + h / 6 * (k1.rate + 2 * k2.rate + 2 * k3.rate + k4.rate),
              y.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
              y.z + h / 6 * (k1.z + 2 * k2.z + 2 * k3.z + k4.z)};
    // The true shape bends only toward the load and never past its direction (-pi/2 < theta
    // <= 0 everywhere); a shot that leaves that band started too steep or too shallow, whatever
    // theta'(1) its wrapped-around path ends with.
    if (y.theta < -M_PI / 2) return {-INFINITY, {}};
    if (y.theta > 0) return {INFINITY, {}};
  }
  // theta decreases from 0: the load bends the beam toward -theta, so across = -z.
  return {y.rate, {y.x, -y.z}};
}

}  // namespace

ElasticaTip SolveCantileverElastica(double k) {
  // theta'(1) rises with theta'(0): negative at -k/2, positive at 0 (for k > 0).
  double low = -k / 2, high = 0.0;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (low + high);
    (Shoot(k, mid).end_slope_rate < 0 ? low : high) = mid;
  }
  return Shoot(k, 0.5 * (low + high)).tip;
}

}  // namespace hapfem::experiments
