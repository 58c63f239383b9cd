#pragma once
// The inextensible Euler elastica of a cantilever under a uniform load of fixed direction: the
// large-deflection oracle of the static mode (docs/ACCURACY.md "Static mode").
//
// Arc length s in [0, L], tangent angle theta(s) from the beam's rest axis, load q per length
// across it. The moment at s carries the load outboard of s, EI theta'(s) = -q int_s^L (x(t) -
// x(s)) dt; differentiating, with x' = cos theta and sigma = s / L, k = q L^3 / (E I):
//   theta'' = k (1 - sigma) cos theta,  theta(0) = 0 (clamped),  theta'(1) = 0 (free end).
// Solved by shooting on theta'(0) in [-k/2, 0] (the small-deflection value is -k/2, and the
// nonlinear moment is smaller), each shot by fourth-order Runge-Kutta; a shot that turns past the
// load's direction counts as too steep and one that turns against the load as too shallow, which
// keeps the bisection on the one physical root.

namespace hapfem::experiments {

struct ElasticaTip {
  double along = 0.0;   // tip position along the rest axis / L (1 at rest)
  double across = 0.0;  // tip deflection along the load / L (k/8 for small k)
};

/// @param load_parameter k = q L^3 / (E I) >= 0.
ElasticaTip SolveCantileverElastica(double load_parameter);

}  // namespace hapfem::experiments
