#include "vertex_lp.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <limits>
#include <vector>

namespace tubewalk::design::detail {
namespace {

/// The basis matrix, its factors and the small vectors of the steps, of fixed size N for the
/// usual state dimensions (decision 181: Eigen's fixed-size LU and solves, unrolled and on the
/// stack) or dynamic (Eigen::Dynamic) otherwise.
template <int N>
struct Basis {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  Mat AB;
  Vec bB, c, res, x, lambda, mu, d, unit;
  Eigen::PartialPivLU<Mat> lu;
  explicit Basis(Index n) : AB(n, n), bB(n), c(n), res(n), x(n), lambda(n), mu(n), d(n), unit(n), lu(n) {}
};

/// Factors A_B and solves x = A_B⁻¹b_B, λ = A_B⁻ᵀc. False on a singular or non-finite basis
/// (the residual of A_Bᵀλ = c shows near-singularity).
template <int N>
bool factor(const MatrixXd& A, const VectorXd& b, const std::vector<int>& rows, Basis<N>& w) {
  const Index n = A.cols();
  for (Index i = 0; i < n; ++i) {
    w.AB.row(i) = A.row(rows[static_cast<std::size_t>(i)]);
    w.bB[i] = b[rows[static_cast<std::size_t>(i)]];
  }
  w.lu.compute(w.AB);
  w.lambda = w.lu.transpose().solve(w.c);
  w.x = w.lu.solve(w.bB);
  if (!w.lambda.allFinite() || !w.x.allFinite()) return false;
  w.res.noalias() = w.AB.transpose() * w.lambda;
  if (!((w.res - w.c).template lpNorm<Eigen::Infinity>() <= 1e-11 * (1.0 + w.c.template lpNorm<Eigen::Infinity>()))) return false;
  w.res.noalias() = w.AB * w.x;
  return (w.res - w.bB).template lpNorm<Eigen::Infinity>() <= 1e-11 * (1.0 + w.bB.template lpNorm<Eigen::Infinity>());
}

/// out[i] = A.row(i)·v for every row i, each sum in the order of Eigen's dot product of a row
/// of a column-major matrix (a_i0 v_0, then + a_ij v_j for j = 1, 2, …: the same doubles), but
/// column by column over contiguous memory (decision 164).
template <class V>
void rowDots(const MatrixXd& A, const V& v, std::vector<double>& out) {
  const Index m = A.rows(), n = A.cols();
  out.resize(static_cast<std::size_t>(m));
  if (n == 0) {
    std::fill(out.begin(), out.end(), 0.0);
    return;
  }
  const double* a = A.data();
  double* o = out.data();
  const double v0 = v[0];
  for (Index i = 0; i < m; ++i) o[i] = a[i] * v0;
  for (Index j = 1; j < n; ++j) {
    const double* col = a + j * m;
    const double vj = v[j];
    for (Index i = 0; i < m; ++i) o[i] += col[i] * vj;
  }
}

template <int N>
bool dualSteps(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
               int max_steps, VectorXd& x, VectorXd& lambda) {
  const Index n = A.cols();
  Basis<N> w(n);
  w.c = c;
  thread_local std::vector<double> ax;
  for (int step = 0; step <= max_steps; ++step) {
    if (!factor(A, b, rows, w) || w.lambda.minCoeff() < 0.0) {
      x = w.x;
      lambda = w.lambda;
      return false;
    }
    Index q = -1;
    double worst = ptol;
    rowDots(A, w.x, ax);
    for (Index i = 0; i < A.rows(); ++i) {
      const double v = ax[static_cast<std::size_t>(i)] - b[i];
      if (v > worst) {
        worst = v;
        q = i;
      }
    }
    if (q < 0) {
      x = w.x;
      lambda = w.lambda;
      return true;
    }
    w.unit = A.row(q).transpose();
    w.mu = w.lu.transpose().solve(w.unit);
    Index leave = -1;
    double ratio = std::numeric_limits<double>::infinity();
    const double mu_tol = 1e-12 * (1.0 + w.mu.template lpNorm<Eigen::Infinity>());
    for (Index i = 0; i < n; ++i)
      if (w.mu[i] > mu_tol && w.lambda[i] / w.mu[i] < ratio) {
        ratio = w.lambda[i] / w.mu[i];
        leave = i;
      }
    if (leave < 0) break;
    rows[static_cast<std::size_t>(leave)] = static_cast<int>(q);
  }
  x = w.x;
  lambda = w.lambda;
  return false;
}

template <int N>
bool primalSteps(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                 double dtol, int max_steps, VectorXd& x, VectorXd& lambda) {
  const Index n = A.cols();
  Basis<N> w(n);
  w.c = c;
  thread_local std::vector<char> in_basis;
  thread_local std::vector<double> adv, axv;
  in_basis.assign(static_cast<std::size_t>(A.rows()), 0);
  bool ok = false;
  for (int step = 0; step <= max_steps; ++step) {
    if (!factor(A, b, rows, w)) break;
    rowDots(A, w.x, axv);
    double worst = -std::numeric_limits<double>::infinity();
    for (Index i = 0; i < A.rows(); ++i) worst = std::max(worst, axv[static_cast<std::size_t>(i)] - b[i]);
    if (worst > ptol) break;
    Index leave = 0;
    w.lambda.minCoeff(&leave);
    if (w.lambda[leave] >= -dtol) {
      ok = true;
      break;
    }
    // Step direction d with A_B d = −e_leave: the leaving row becomes slack, the others stay tight;
    // cᵀd = −λ_leave > 0.
    w.unit.setZero();
    w.unit[leave] = -1.0;
    w.d = w.lu.solve(w.unit);
    std::fill(in_basis.begin(), in_basis.end(), 0);
    for (int r : rows) in_basis[static_cast<std::size_t>(r)] = 1;
    Index enter = -1;
    double t_min = std::numeric_limits<double>::infinity();
    const double d_tol = 1e-12 * (1.0 + w.d.template lpNorm<Eigen::Infinity>());
    rowDots(A, w.d, adv);
    for (Index i = 0; i < A.rows(); ++i) {
      if (in_basis[static_cast<std::size_t>(i)] != 0) continue;
      const double ad = adv[static_cast<std::size_t>(i)];
      if (ad <= d_tol) continue;
      const double t = std::max(0.0, b[i] - axv[static_cast<std::size_t>(i)]) / ad;
      if (t < t_min) {
        t_min = t;
        enter = i;
      }
    }
    if (enter < 0) break;
    rows[static_cast<std::size_t>(leave)] = static_cast<int>(enter);
  }
  x = w.x;
  lambda = w.lambda;
  return ok;
}

}  // namespace

// The steps at the basis size n: fixed-size Eigen types for n = 2 … 8 (decision 181).
bool dualSimplex(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                 int max_steps, VectorXd& x, VectorXd& lambda) {
  if (static_cast<Index>(rows.size()) != A.cols() || c.size() != A.cols()) return false;
  switch (A.cols()) {
    case 2: return dualSteps<2>(A, b, c, rows, ptol, max_steps, x, lambda);
    case 3: return dualSteps<3>(A, b, c, rows, ptol, max_steps, x, lambda);
    case 4: return dualSteps<4>(A, b, c, rows, ptol, max_steps, x, lambda);
    case 5: return dualSteps<5>(A, b, c, rows, ptol, max_steps, x, lambda);
    case 6: return dualSteps<6>(A, b, c, rows, ptol, max_steps, x, lambda);
    case 7: return dualSteps<7>(A, b, c, rows, ptol, max_steps, x, lambda);
    case 8: return dualSteps<8>(A, b, c, rows, ptol, max_steps, x, lambda);
    default: return dualSteps<Eigen::Dynamic>(A, b, c, rows, ptol, max_steps, x, lambda);
  }
}

bool primalSimplex(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                   double dtol, int max_steps, VectorXd& x, VectorXd& lambda) {
  if (static_cast<Index>(rows.size()) != A.cols() || c.size() != A.cols()) return false;
  switch (A.cols()) {
    case 2: return primalSteps<2>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
    case 3: return primalSteps<3>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
    case 4: return primalSteps<4>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
    case 5: return primalSteps<5>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
    case 6: return primalSteps<6>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
    case 7: return primalSteps<7>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
    case 8: return primalSteps<8>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
    default: return primalSteps<Eigen::Dynamic>(A, b, c, rows, ptol, dtol, max_steps, x, lambda);
  }
}

}  // namespace tubewalk::design::detail
