// hapfem-kernels (Google Benchmark): the kernels of one grouped step, timed against their
// alternatives in one run, to choose the linear solver by measurement (docs/PERFORMANCE.md).
//
// One substitution (forward + backward) with the constant group matrix A_j of the issue's
// beam (experiments::PerformanceBeam, dt = 1 ms) taken as one group
// at resolutions k = 2..8 (24 k^3 tets), by
//   - our supernodal substitutions on CHOLMOD's factor, double and single precision
//     (SparseCholesky: what the solver uses);
//   - CHOLMOD's own cholmod_solve2 on the same factor (through the BLAS it links);
//   - Eigen's SimplicialLLT (AMD ordering);
//   - a dense Cholesky (Eigen LLT), double and single, for the small sizes only;
// plus the interface-compliance product of the robust bind, the substitution with a factor's
// dense interface block, and the shape-matching rotation.
//
//   build/release/bench/kernels/hapfem-kernels --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true      (one command line)

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>

#include "solver/cholmod_view.h"
#include "solver/experiments/experiments.h"
#include "solver/group_system.h"
#include "solver/packed_symmetric_matrix.h"
#include "solver/polar_decomposition.h"
#include "solver/sparse_cholesky.h"

namespace {

using namespace hapfem;

// A_j of the whole beam at resolution k (experiments::PerformanceBeam), over its free DOFs.
Eigen::SparseMatrix<double> BeamSystem(int k) {
  const FemModel model = experiments::MakeBeam(experiments::PerformanceBeam(k));
  std::vector<int> tets(model.mesh().num_tets());
  for (int t = 0; t < model.mesh().num_tets(); ++t) tets[t] = t;
  Eigen::VectorXd mass;
  const BlockSparseMatrix3 a = AssembleGroupSystem(model, model.mesh(), tets, 1e-3, &mass);
  std::vector<uint8_t> fixed(model.num_nodes());
  for (int i = 0; i < model.num_nodes(); ++i) fixed[i] = model.is_fixed()[i];
  return a.ToSparse(fixed);
}

const Eigen::SparseMatrix<double>& System(int k) {
  static std::vector<std::unique_ptr<Eigen::SparseMatrix<double>>> cache(16);
  if (!cache[k]) cache[k] = std::make_unique<Eigen::SparseMatrix<double>>(BeamSystem(k));
  return *cache[k];
}

void Label(benchmark::State& state, const Eigen::SparseMatrix<double>& a) {
  state.counters["dofs"] = static_cast<double>(a.rows());
  state.counters["tets"] = 24.0 * state.range(0) * state.range(0) * state.range(0);
}

void BM_SupernodalOwn(benchmark::State& state, FactorPrecision precision) {
  const Eigen::SparseMatrix<double>& a = System(static_cast<int>(state.range(0)));
  const SparseCholesky factor(a, {}, precision);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(a.rows(), -1.0, 1.0);
  Eigen::VectorXd x(a.rows());
  SparseCholesky::Workspace work = factor.MakeWorkspace();
  for (auto _ : state) {
    factor.Solve(b, &x, &work);
    benchmark::DoNotOptimize(x.data());
  }
  Label(state, a);
  state.counters["factor_entries"] = static_cast<double>(factor.factor_nonzeros());
}

void BM_CholmodSolve(benchmark::State& state) {
  Eigen::SparseMatrix<double> lower =
      System(static_cast<int>(state.range(0))).triangularView<Eigen::Lower>();
  lower.makeCompressed();
  cholmod_common common;
  cholmod_start(&common);
  common.supernodal = CHOLMOD_SUPERNODAL;
  cholmod_sparse view = ViewLower(lower);
  cholmod_factor* l = cholmod_analyze(&view, &common);
  cholmod_factorize(&view, l, &common);
  cholmod_dense* b = cholmod_ones(view.nrow, 1, CHOLMOD_REAL, &common);
  cholmod_dense *x = nullptr, *y = nullptr, *e = nullptr;
  for (auto _ : state) {
    cholmod_solve2(CHOLMOD_A, l, b, nullptr, &x, nullptr, &y, &e, &common);
    benchmark::DoNotOptimize(x->x);
  }
  state.counters["dofs"] = static_cast<double>(lower.rows());
  cholmod_free_dense(&x, &common);
  cholmod_free_dense(&y, &common);
  cholmod_free_dense(&e, &common);
  cholmod_free_dense(&b, &common);
  cholmod_free_factor(&l, &common);
  cholmod_finish(&common);
}

void BM_EigenSimplicial(benchmark::State& state) {
  const Eigen::SparseMatrix<double>& a = System(static_cast<int>(state.range(0)));
  const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(a);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(a.rows(), -1.0, 1.0);
  Eigen::VectorXd x(a.rows());
  for (auto _ : state) {
    x = llt.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
  Label(state, a);
}

template <typename Scalar>
void BM_Dense(benchmark::State& state) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const Eigen::SparseMatrix<double>& a = System(static_cast<int>(state.range(0)));
  const Eigen::LLT<Matrix> llt(Matrix(a.cast<Scalar>()));
  const Vector b = Vector::LinSpaced(a.rows(), -1, 1);
  Vector x = b;
  for (auto _ : state) {
    x = b;
    llt.matrixL().solveInPlace(x);
    llt.matrixU().solveInPlace(x);
    benchmark::DoNotOptimize(x.data());
  }
  Label(state, a);
}

// The robust bind's per-iteration product: F_j (single precision, symmetric) times the slot
// forces, for an interface of s x s nodes on both sides of a slab (2 s^2 nodes, 6 s^2 DOFs), as
// eight such matrices (a step's worth with 8 slabs): the full matrix (Eigen), its lower triangle
// through Eigen's selfadjointView, and the packed triangle in float (PackedSymmetricMatrix<float>:
// the interface positions) and in half (the CG's products where the CPU converts half). Second
// argument 1: the caches are flushed before each pass, as the step's substitutions flush them.
enum class ProductKind { kFull, kSelfAdjointView, kPacked, kPackedHalf };

template <ProductKind kind>
void BM_InterfaceProduct(benchmark::State& state) {
  constexpr int kMatrices = 8;
  const int s = static_cast<int>(state.range(0));
  const bool from_memory = state.range(1) != 0;
  const int n = 6 * s * s;
  std::vector<Eigen::MatrixXf> full;
  std::vector<PackedSymmetricMatrix<float>> packed;
  std::vector<PackedSymmetricMatrix<Eigen::half>> packed_half;
  for (int m = 0; m < kMatrices; ++m) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
    const Eigen::MatrixXd f = a + a.transpose();
    if (kind == ProductKind::kPacked) {
      packed.emplace_back(f);
    } else if (kind == ProductKind::kPackedHalf) {
      packed_half.emplace_back(f);
    } else {
      full.push_back(f.cast<float>());
    }
  }
  const Eigen::VectorXf in = Eigen::VectorXf::Random(n);
  Eigen::VectorXf out(n);
  std::vector<float> flush(from_memory ? 16 << 20 : 0, 1.0f);  // 64 MB: past the caches here
  for (auto _ : state) {
    if (from_memory) {
      state.PauseTiming();
      for (size_t i = 0; i < flush.size(); i += 16) flush[i] += 1.0f;
      benchmark::DoNotOptimize(flush.data());
      state.ResumeTiming();
    }
    for (int m = 0; m < kMatrices; ++m) {
      if constexpr (kind == ProductKind::kFull) {
        out.noalias() = full[m] * in;
      } else if constexpr (kind == ProductKind::kSelfAdjointView) {
        out.noalias() = full[m].selfadjointView<Eigen::Lower>() * in;
      } else if constexpr (kind == ProductKind::kPacked) {
        packed[m].Multiply(in, &out);
      } else {
        packed_half[m].Multiply(in, &out);
      }
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.counters["slots"] = n;
}

// One substitution with the dense tail (interface) block of a factor, single precision, 6 s^2
// DOFs: the interface positions took two of these before the step took them from one product
// with F_j (BM_InterfaceProduct<kPacked>, docs/PERFORMANCE.md "Many groups", change 4); the step
// now does none.
void BM_InterfaceTailSolve(benchmark::State& state) {
  const int s = static_cast<int>(state.range(0));
  const int n = 6 * s * s;
  const Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n);
  const Eigen::MatrixXf l =
      (a * a.transpose() + n * Eigen::MatrixXf::Identity(n, n)).llt().matrixL();
  const Eigen::VectorXf b = Eigen::VectorXf::Random(n);
  Eigen::VectorXf x(n);
  for (auto _ : state) {
    x = b;
    l.triangularView<Eigen::Lower>().solveInPlace(x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["slots"] = n;
}

void BM_ShapeMatchingRotation(benchmark::State& state) {
  const Mat3 apq = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix() *
                   Vec3(1.2, 0.9, 1.05).asDiagonal();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (auto _ : state) {
    q = Eigen::Quaterniond(Eigen::AngleAxisd(0.29, Vec3(1, 2, 3).normalized()));  // warm start
    benchmark::DoNotOptimize(ExtractRotation(apq, 20, &q));
  }
}

constexpr int kFirst = 2, kLast = 8, kDenseLast = 4;  // 192 .. 12288 tets; dense up to 1536

BENCHMARK_CAPTURE(BM_SupernodalOwn, double, FactorPrecision::kDouble)
    ->DenseRange(kFirst, kLast)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SupernodalOwn, single, FactorPrecision::kSingle)
    ->DenseRange(kFirst, kLast)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CholmodSolve)->DenseRange(kFirst, kLast)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EigenSimplicial)->DenseRange(kFirst, kLast)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Dense<double>)->DenseRange(kFirst, kDenseLast)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Dense<float>)->DenseRange(kFirst, kDenseLast)->Unit(benchmark::kMicrosecond);
// Interface sizes s = 5, 9, 11, in and out of cache; 300 iterations, since the flushes are not
// timed but take milliseconds each.
void InterfaceProductArgs(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{5, 9, 11}, {0, 1}})->Iterations(300)->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_InterfaceProduct<ProductKind::kFull>)->Apply(InterfaceProductArgs);
BENCHMARK(BM_InterfaceProduct<ProductKind::kSelfAdjointView>)->Apply(InterfaceProductArgs);
BENCHMARK(BM_InterfaceProduct<ProductKind::kPacked>)->Apply(InterfaceProductArgs);
#ifdef __F16C__
BENCHMARK(BM_InterfaceProduct<ProductKind::kPackedHalf>)->Apply(InterfaceProductArgs);
#endif
BENCHMARK(BM_InterfaceTailSolve)->Arg(5)->Arg(9)->Arg(11)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ShapeMatchingRotation)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
