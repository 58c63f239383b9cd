#include "solver/dense_solve.h"

#include <cmath>
#include <utility>

namespace hapfem {

bool CholeskyInPlace(Eigen::MatrixXd* a, int n) {
  Eigen::MatrixXd& m = *a;
  for (int j = 0; j < n; ++j) {
    double d = m(j, j);
    for (int k = 0; k < j; ++k) d -= m(j, k) * m(j, k);
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    m(j, j) = d;
    for (int i = j + 1; i < n; ++i) {
      double s = m(i, j);
      for (int k = 0; k < j; ++k) s -= m(i, k) * m(j, k);
      m(i, j) = s / d;
    }
  }
  return true;
}

void CholeskySolveInPlace(const Eigen::MatrixXd& l, int n, double* b) {
  for (int i = 0; i < n; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l(i, k) * b[k];
    b[i] = s / l(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= l(k, i) * b[k];
    b[i] = s / l(i, i);
  }
}

bool LuInPlace(Eigen::MatrixXd* a, int n, int* pivots) {
  Eigen::MatrixXd& m = *a;
  for (int j = 0; j < n; ++j) {
    int p = j;
    for (int i = j + 1; i < n; ++i)
      if (std::abs(m(i, j)) > std::abs(m(p, j))) p = i;
    pivots[j] = p;
    if (!(std::abs(m(p, j)) > 0)) return false;
    if (p != j)
      for (int k = 0; k < n; ++k) std::swap(m(j, k), m(p, k));
    for (int i = j + 1; i < n; ++i) {
      m(i, j) /= m(j, j);
      const double f = m(i, j);
      for (int k = j + 1; k < n; ++k) m(i, k) -= f * m(j, k);
    }
  }
  return true;
}

void LuSolveInPlace(const Eigen::MatrixXd& lu, int n, const int* pivots, Eigen::MatrixXd* b) {
  Eigen::MatrixXd& x = *b;
  for (int c = 0; c < x.cols(); ++c) {
    for (int j = 0; j < n; ++j)
      if (pivots[j] != j) std::swap(x(j, c), x(pivots[j], c));
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < i; ++k) x(i, c) -= lu(i, k) * x(k, c);
    for (int i = n - 1; i >= 0; --i) {
      for (int k = i + 1; k < n; ++k) x(i, c) -= lu(i, k) * x(k, c);
      x(i, c) /= lu(i, i);
    }
  }
}

}  // namespace hapfem
