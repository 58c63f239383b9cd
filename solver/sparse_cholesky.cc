#include "solver/sparse_cholesky.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "solver/cholmod_view.h"

namespace hapfem {
namespace {

// One supernode of L: columns [first_col, first_col + cols) with the same row pattern, stored
// column-major as a rows x cols dense block whose top cols x cols part is lower triangular.
struct Supernode {
  int first_col;
  int cols;
  int rows;
  int row_offset;        // into the row indices; the first `cols` of them are the columns
  int64_t value_offset;  // into the values
};

// The supernodal substitutions, on a vector v whose entry for permuted index i is v[i - base]:
// the whole vector (base 0, from supernode 0) or a tail of it.
template <typename Scalar>
class SupernodalFactor {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  explicit SupernodalFactor(const cholmod_factor& l) {
    const int* super = static_cast<const int*>(l.super);
    const int* pi = static_cast<const int*>(l.pi);
    const int* px = static_cast<const int*>(l.px);
    const int* s = static_cast<const int*>(l.s);
    const double* x = static_cast<const double*>(l.x);
    for (size_t k = 0; k < l.nsuper; ++k) {
      supernodes_.push_back({super[k], super[k + 1] - super[k], pi[k + 1] - pi[k], pi[k],
                             static_cast<int64_t>(px[k])});
    }
    rows_.assign(s, s + l.ssize);
    values_ =
        Eigen::Map<const Eigen::VectorXd>(x, static_cast<Eigen::Index>(l.xsize)).cast<Scalar>();
    gather_rows_ = std::max<Eigen::Index>(static_cast<Eigen::Index>(l.maxesize), 1);
  }

  int num_supernodes() const { return static_cast<int>(supernodes_.size()); }
  int64_t nonzeros() const { return values_.size(); }
  /// The length of the `gather` scratch the substitutions take.
  Eigen::Index gather_rows() const { return gather_rows_; }

  /// v = L^-1 v on the columns [begin, end), first to last, with v zero on the columns before
  /// begin (absent when base > 0); the rows from end on get the columns' updates only, so that
  /// with begin = 0 they hold v_e - L_eb L_bb^-1 v_b. gather: gather_rows() of scratch.
  void Forward(Scalar* v, int base, int begin, int end, Vector* gather) const {
    if (begin >= end) return;
    for (int k = SupernodeOf(begin); k < num_supernodes() && supernodes_[k].first_col < end; ++k) {
      const Supernode& sn = supernodes_[k];
      const Eigen::Map<const Matrix> block(values_.data() + sn.value_offset, sn.rows, sn.cols);
      const int skip = std::max(begin - sn.first_col, 0);  // columns of sn before begin
      const int cols = std::min(sn.cols, end - sn.first_col) - skip;
      const int later = sn.cols - skip - cols;  // columns of sn from end on
      Eigen::Map<Vector> xs(v + sn.first_col + skip - base, cols);
      block.block(skip, skip, cols, cols).template triangularView<Eigen::Lower>().solveInPlace(xs);
      if (later > 0) {
        Eigen::Map<Vector>(v + sn.first_col + skip + cols - base, later).noalias() -=
            block.block(skip + cols, skip, later, cols) * xs;
      }
      const int below = sn.rows - sn.cols;
      if (below == 0) continue;
      gather->head(below).noalias() = block.block(sn.cols, skip, below, cols) * xs;
      const int* row = rows_.data() + sn.row_offset + sn.cols;
      for (int i = 0; i < below; ++i) v[row[i] - base] -= (*gather)[i];
    }
  }

  /// v = L^-T v on the columns [begin, end), last to first, where v holds the solution on the
  /// columns from end on (read only) and is not read before begin (absent when base > 0).
  /// gather: as Forward's.
  void Backward(Scalar* v, int base, int begin, int end, Vector* gather) const {
    if (begin >= end) return;
    for (int k = SupernodeOf(end - 1);
         k >= 0 && supernodes_[k].first_col + supernodes_[k].cols > begin; --k) {
      const Supernode& sn = supernodes_[k];
      const Eigen::Map<const Matrix> block(values_.data() + sn.value_offset, sn.rows, sn.cols);
      const int skip = std::max(begin - sn.first_col, 0);           // columns before begin
      const int known = std::max(sn.first_col + sn.cols - end, 0);  // columns from end on
      const int cols = sn.cols - skip - known;
      Eigen::Map<Vector> xs(v + sn.first_col + skip - base, cols);
      if (known > 0) {
        const Eigen::Map<const Vector> solved(v + sn.first_col + sn.cols - known - base, known);
        xs.noalias() -= block.block(skip + cols, skip, known, cols).transpose() * solved;
      }
      const int below = sn.rows - sn.cols;
      if (below > 0) {
        const int* row = rows_.data() + sn.row_offset + sn.cols;
        for (int i = 0; i < below; ++i) (*gather)[i] = v[row[i] - base];
        xs.noalias() -= block.block(sn.cols, skip, below, cols).transpose() * gather->head(below);
      }
      block.block(skip, skip, cols, cols)
          .template triangularView<Eigen::Lower>()
          .transpose()
          .solveInPlace(xs);
    }
  }

 private:
  // The supernode holding column `col`.
  int SupernodeOf(int col) const {
    const auto after =
        std::upper_bound(supernodes_.begin(), supernodes_.end(), col,
                         [](int c, const Supernode& sn) { return c < sn.first_col; });
    return static_cast<int>(after - supernodes_.begin()) - 1;
  }

  std::vector<Supernode> supernodes_;
  std::vector<int> rows_;
  Vector values_;
  Eigen::Index gather_rows_ = 1;  // the most rows below a supernode's triangle
};

// A fill-reducing order with the tail DOFs last: the better of AMD and METIS (fewer nonzeros
// in L) on the matrix without the tail, then the tail in its given order (after the others
// are eliminated the tail block is dense, so its own order does not matter). Empty if CHOLMOD
// fails.
std::vector<int> OrderWithTailLast(const Eigen::SparseMatrix<double>& lower,
                                   const std::vector<int>& tail, cholmod_common* common) {
  const int n = static_cast<int>(lower.rows());
  std::vector<int> inner_index(n, 0);
  for (int dof : tail) inner_index.at(dof) = -1;
  std::vector<int> inner;  // original DOF of each inner index
  for (int dof = 0; dof < n; ++dof) {
    if (inner_index[dof] == 0) {
      inner_index[dof] = static_cast<int>(inner.size());
      inner.push_back(dof);
    }
  }
  std::vector<Eigen::Triplet<double>> entries;
  for (int col = 0; col < n; ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(lower, col); it; ++it) {
      if (inner_index[it.row()] >= 0 && inner_index[col] >= 0)
        entries.emplace_back(inner_index[it.row()], inner_index[col], it.value());
    }
  }
  const int m = static_cast<int>(inner.size());
  Eigen::SparseMatrix<double> inner_lower(m, m);
  inner_lower.setFromTriplets(entries.begin(), entries.end());
  inner_lower.makeCompressed();
  cholmod_sparse view = ViewLower(inner_lower);
  common->nmethods = 2;
  common->method[0].ordering = CHOLMOD_AMD;
  common->method[1].ordering = CHOLMOD_METIS;
  cholmod_factor* symbolic = m > 0 ? cholmod_analyze(&view, common) : nullptr;
  if (m > 0 && !symbolic) return {};
  std::vector<int> order;
  if (symbolic) {
    const int* perm = static_cast<const int*>(symbolic->Perm);
    for (int k = 0; k < m; ++k) order.push_back(inner[perm[k]]);
    cholmod_free_factor(&symbolic, common);
  }
  order.insert(order.end(), tail.begin(), tail.end());
  return order;
}

}  // namespace

struct SparseCholesky::Impl {
  int size = 0;
  std::vector<int> perm;  // permuted index k holds original DOF perm[k]
  int tail_begin = 0;     // permuted index of the first tail DOF; the tail is [tail_begin, size)
  std::unique_ptr<SupernodalFactor<double>> factor_d;
  std::unique_ptr<SupernodalFactor<float>> factor_f;

  // z = P b, then the forward substitution over the permuted columns before `end`.
  void ForwardBefore(int end, const Eigen::VectorXd& b, Workspace* w) const {
    Dispatch(w, [&](const auto& f, auto& z, auto& gather) {
      using Scalar = typename std::decay_t<decltype(z)>::Scalar;
      for (int k = 0; k < size; ++k) z[k] = static_cast<Scalar>(b[perm[k]]);
      f.Forward(z.data(), 0, 0, end, &gather);
    });
  }

  // Calls op(factor, z, gather) with the factor and w's vectors of its precision.
  template <typename Op>
  void Dispatch(Workspace* w, Op&& op) const {
    if (factor_d) {
      op(*factor_d, w->z_d, w->gather_d);
    } else {
      op(*factor_f, w->z_f, w->gather_f);
    }
  }
};

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& a, const std::vector<int>& tail,
                               FactorPrecision precision)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.size = static_cast<int>(a.rows());
  cholmod_common common;
  cholmod_start(&common);
  common.supernodal = CHOLMOD_SUPERNODAL;
  common.print = 0;
  common.error_handler = nullptr;

  Eigen::SparseMatrix<double> lower = a.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  cholmod_sparse view = ViewLower(lower);

  cholmod_factor* l = nullptr;
  if (tail.empty()) {
    l = cholmod_analyze(&view, &common);
  } else {
    std::vector<int> order = OrderWithTailLast(lower, tail, &common);
    if (!order.empty()) {
      common.nmethods = 1;
      common.method[0].ordering = CHOLMOD_GIVEN;
      common.postorder = false;  // keep the tail last, in its order (the rest is postordered)
      l = cholmod_analyze_p(&view, order.data(), nullptr, 0, &common);
    }
  }
  const bool ok =
      l && cholmod_factorize(&view, l, &common) && common.status == CHOLMOD_OK && l->is_super;
  if (!ok) {
    const int status = common.status;
    if (l) cholmod_free_factor(&l, &common);
    cholmod_finish(&common);
    throw std::runtime_error("sparse Cholesky: factorization failed (CHOLMOD status " +
                             std::to_string(status) +
                             "; the matrix must be symmetric positive definite)");
  }

  const int* perm = static_cast<const int*>(l->Perm);
  s.perm.assign(perm, perm + s.size);
  s.tail_begin = s.size - static_cast<int>(tail.size());
  bool tail_last = true;
  for (size_t k = 0; k < tail.size(); ++k)
    tail_last = tail_last && s.perm[s.tail_begin + k] == tail[k];
  if (tail_last) {
    if (precision == FactorPrecision::kDouble) {
      s.factor_d = std::make_unique<SupernodalFactor<double>>(*l);
    } else {
      s.factor_f = std::make_unique<SupernodalFactor<float>>(*l);
    }
  }
  cholmod_free_factor(&l, &common);
  cholmod_finish(&common);
  if (!tail_last) throw std::runtime_error("sparse Cholesky: CHOLMOD did not keep the tail last");
}

SparseCholesky::Workspace SparseCholesky::MakeWorkspace() const {
  const Impl& s = *impl_;
  Workspace w;
  s.Dispatch(&w, [&](auto& f, auto& z, auto& gather) {
    z.setZero(s.size);
    gather.setZero(f.gather_rows());
  });
  return w;
}

SparseCholesky::~SparseCholesky() = default;

int SparseCholesky::size() const { return impl_->size; }

int64_t SparseCholesky::factor_nonzeros() const {
  return impl_->factor_d ? impl_->factor_d->nonzeros() : impl_->factor_f->nonzeros();
}

void SparseCholesky::Solve(const Eigen::VectorXd& b, Eigen::VectorXd* x, Workspace* w) const {
  Forward(b, w);
  Backward(x, w);
}

void SparseCholesky::Forward(const Eigen::VectorXd& b, Workspace* w) const {
  impl_->ForwardBefore(impl_->size, b, w);
}

void SparseCholesky::ForwardBeforeTail(const Eigen::VectorXd& b, Workspace* w) const {
  impl_->ForwardBefore(impl_->tail_begin, b, w);
}

void SparseCholesky::TailOfForward(Eigen::VectorXd* c, Workspace* w) const {
  const Impl& s = *impl_;
  s.Dispatch(w, [&](const auto&, auto& z, auto&) {
    *c = z.tail(s.size - s.tail_begin).template cast<double>();
  });
}

void SparseCholesky::Backward(Eigen::VectorXd* x, Workspace* w) const {
  const Impl& s = *impl_;
  s.Dispatch(w, [&](const auto& f, auto& z, auto& gather) {
    f.Backward(z.data(), 0, 0, s.size, &gather);
    for (int k = 0; k < s.size; ++k) (*x)[s.perm[k]] = static_cast<double>(z[k]);
  });
}

void SparseCholesky::BackwardGivenTail(const Eigen::VectorXd& x_tail, Eigen::VectorXd* x,
                                       Workspace* w) const {
  const Impl& s = *impl_;
  s.Dispatch(w, [&](const auto& f, auto& z, auto& gather) {
    using Scalar = typename std::decay_t<decltype(z)>::Scalar;
    z.tail(x_tail.size()) = x_tail.template cast<Scalar>();
    f.Backward(z.data(), 0, 0, s.tail_begin, &gather);
    for (int k = 0; k < s.size; ++k) (*x)[s.perm[k]] = static_cast<double>(z[k]);
  });
}

Eigen::MatrixXd SparseCholesky::TailInverse() const {
  const Impl& s = *impl_;
  const int m = s.size - s.tail_begin;
  Eigen::MatrixXd inverse(m, m);
  Workspace w = MakeWorkspace();
  s.Dispatch(&w, [&](const auto& f, auto& z, auto& gather) {
    auto t = z.tail(m);  // the substitutions below see only the tail (base tail_begin)
    for (int col = 0; col < m; ++col) {
      t.setZero();
      t[col] = 1;
      f.Forward(t.data(), s.tail_begin, s.tail_begin, s.size, &gather);
      f.Backward(t.data(), s.tail_begin, s.tail_begin, s.size, &gather);
      inverse.col(col) = t.template cast<double>();
    }
  });
  return inverse;
}

}  // namespace hapfem
