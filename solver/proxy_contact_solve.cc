// ProxyContact: the complementarity problem of the contact forces.
#include "solver/proxy_contact.h"

#include <algorithm>
#include <cmath>

#include "solver/dense_solve.h"

namespace hapfem {

void ProxyContact::SolveNormal() {
  // Frictionless: lambda_k = z_k n_k. The gaps are affine in z, g = h + D z, with h the gaps
  // with no contact force at all (the step applied last step's; Unloaded removes them).
  const int m = static_cast<int>(contacts_.size());
  if (m == 0) return;
  // Held points (a grasp, SolveHeld) keep their forces here: in h, out of z.
  for (int k = 0; k < m; ++k) {
    const Contact& c = contacts_[k];
    z_[k] = c.held ? 0.0 : std::max(0.0, c.normal.dot(c.lambda_prev));
    h_[k] = c.gap + c.normal.dot(c.unloaded);
    for (int l = 0; l < m && !c.held; ++l)
      if (contacts_[l].held)
        h_[k] += c.normal.dot(w_[static_cast<size_t>(k) * m + l] * contacts_[l].lambda);
  }
  const double tol = settings_.gap_tolerance_m;
  const auto gap_of = [&](int k) { return h_[k] + d_.row(k).head(m).dot(z_.head(m)); };

  // Active set: solve D_AA z_A = -h_A with the rest at zero; drop negative forces, add open
  // violated gaps; a few rounds.
  for (int k = 0; k < m; ++k) in_active_[k] = !contacts_[k].held && (z_[k] > 0 || gap_of(k) < 0);
  for (int round = 0; round < 2 * m + 2; ++round) {
    active_.clear();
    for (int k = 0; k < m; ++k)
      if (in_active_[k]) active_.push_back(k);
    const int a = static_cast<int>(active_.size());
    // Contacts on the same nodes (a node and an edge next to it) make D nearly singular; a
    // compliance of 1e-9 of the mean diagonal keeps the forces bounded and moves the gaps by
    // far less than the tolerance.
    double trace = 0.0;
    for (int i = 0; i < a; ++i) trace += d_(active_[i], active_[i]);
    for (int i = 0; i < a; ++i) {
      rhs_[i] = -h_[active_[i]];
      for (int j = 0; j < a; ++j) dense_(i, j) = d_(active_[i], active_[j]);
      dense_(i, i) += 1e-9 * trace / a;
    }
    if (!CholeskyInPlace(&dense_, a)) break;  // degenerate: Gauss-Seidel alone below
    CholeskySolveInPlace(dense_, a, rhs_.data());
    z_.head(m).setZero();
    bool changed = false;
    for (int i = 0; i < a; ++i) {
      if (rhs_[i] < 0) {
        in_active_[active_[i]] = 0;
        changed = true;
      } else {
        z_[active_[i]] = rhs_[i];
      }
    }
    if (changed) continue;  // the negative ones are out (their z is already zero)
    for (int k = 0; k < m; ++k) {
      if (!in_active_[k] && !contacts_[k].held && gap_of(k) < -tol) {
        in_active_[k] = 1;
        changed = true;
      }
    }
    if (!changed) break;
  }
  // Projected Gauss-Seidel: exact when the active set was, and a safe answer when it was not.
  for (int sweep = 0; sweep < settings_.solver_iterations; ++sweep) {
    double worst = 0.0;
    for (int k = 0; k < m; ++k) {
      if (contacts_[k].held) continue;
      const double g = gap_of(k);
      const double next = std::max(0.0, z_[k] - g / d_(k, k));
      worst = std::max(worst, std::abs(next - z_[k]) * d_(k, k));
      z_[k] = next;
    }
    if (worst <= tol) break;
  }
  for (int k = 0; k < m; ++k) {
    if (contacts_[k].held) continue;
    contacts_[k].lambda = z_[k] * contacts_[k].normal;
    contacts_[k].gap = gap_of(k);
  }
}

void ProxyContact::SolveWithFriction() {
  // Projected Gauss-Seidel on the 3D forces: normal, then tangential within the Coulomb cone
  // |lambda_t| <= mu lambda_n, the tangential target being no slip in this step.
  const int m = static_cast<int>(contacts_.size());
  const double mu = settings_.friction;
  const auto moved = [&](int k) {  // displacement of contact k relative to its proxy, so far
    Vec3 u = contacts_[k].unloaded;
    for (int l = 0; l < m; ++l)
      u.noalias() += w_[static_cast<size_t>(k) * m + l] * contacts_[l].lambda;
    return u;
  };
  for (Contact& c : contacts_) {
    if (c.held) continue;
    const double ln = std::max(0.0, c.normal.dot(c.lambda));
    Vec3 lt = c.lambda - c.normal.dot(c.lambda) * c.normal;
    if (lt.norm() > mu * ln) lt *= mu * ln / lt.norm();
    c.lambda = ln * c.normal + lt;
  }
  for (int sweep = 0; sweep < settings_.solver_iterations; ++sweep) {
    double worst = 0.0;
    for (int k = 0; k < m; ++k) {
      Contact& c = contacts_[k];
      if (c.held) continue;
      const Mat3& wkk = w_[static_cast<size_t>(k) * m + k];
      Vec3 u = moved(k);
      const double ln = c.normal.dot(c.lambda);
      const double ln_next = std::max(0.0, ln - (c.gap + c.normal.dot(u)) / d_(k, k));
      const Vec3 before = c.lambda;
      c.lambda += (ln_next - ln) * c.normal;
      u.noalias() += wkk * (c.lambda - before);
      const Vec3 slip = c.slip + u - c.normal.dot(c.slip + u) * c.normal;
      const double wt = std::max((wkk.trace() - d_(k, k)) / 2.0, 1e-12);
      Vec3 lt = c.lambda - ln_next * c.normal - slip / wt;
      if (lt.norm() > mu * ln_next) lt *= (lt.norm() > 0 ? mu * ln_next / lt.norm() : 0.0);
      c.lambda = ln_next * c.normal + lt;
      worst = std::max(worst, (c.lambda - before).norm() * d_(k, k));
    }
    if (worst <= settings_.gap_tolerance_m) break;
  }
  for (int k = 0; k < m; ++k)
    if (!contacts_[k].held) contacts_[k].gap += contacts_[k].normal.dot(moved(k));
}

}  // namespace hapfem
