#include "vertex_lp.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <limits>
#include <vector>

namespace tubewalk::design::detail {
namespace {

/// Factors A_B and solves x = A_B⁻¹b_B, λ = A_B⁻ᵀc. False on a singular or non-finite basis
/// (the residual of A_Bᵀλ = c shows near-singularity).
bool factor(const MatrixXd& A, const VectorXd& b, const VectorXd& c, const std::vector<int>& rows,
            Eigen::PartialPivLU<MatrixXd>& lu, VectorXd& x, VectorXd& lambda) {
  const Index n = A.cols();
  // The basis matrix, its right-hand side and the residual products in per-thread buffers
  // (decision 169: the same operations as with fresh temporaries, without their heap calls).
  thread_local MatrixXd AB;
  thread_local VectorXd bB, res;
  AB.resize(n, n);
  bB.resize(n);
  res.resize(n);
  for (Index i = 0; i < n; ++i) {
    AB.row(i) = A.row(rows[static_cast<std::size_t>(i)]);
    bB[i] = b[rows[static_cast<std::size_t>(i)]];
  }
  lu.compute(AB);
  lambda.resize(n);
  x.resize(n);
  lambda = lu.transpose().solve(c);
  x = lu.solve(bB);
  if (!lambda.allFinite() || !x.allFinite()) return false;
  res.noalias() = AB.transpose() * lambda;
  if (!((res - c).lpNorm<Eigen::Infinity>() <= 1e-11 * (1.0 + c.lpNorm<Eigen::Infinity>()))) return false;
  res.noalias() = AB * x;
  return (res - bB).lpNorm<Eigen::Infinity>() <= 1e-11 * (1.0 + bB.lpNorm<Eigen::Infinity>());
}

/// out[i] = A.row(i)·v for every row i, each sum in the order of Eigen's dot product of a row
/// of a column-major matrix (a_i0 v_0, then + a_ij v_j for j = 1, 2, …: the same doubles), but
/// column by column over contiguous memory (decision 164).
void rowDots(const MatrixXd& A, const VectorXd& v, std::vector<double>& out) {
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

}  // namespace

bool dualSimplex(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                 int max_steps, VectorXd& x, VectorXd& lambda) {
  const Index n = A.cols();
  if (static_cast<Index>(rows.size()) != n) return false;
  thread_local Eigen::PartialPivLU<MatrixXd> lu;  // decision 169: reused, no allocation per call
  for (int step = 0; step <= max_steps; ++step) {
    if (!factor(A, b, c, rows, lu, x, lambda) || lambda.minCoeff() < 0.0) return false;
    Index q = -1;
    double worst = ptol;
    thread_local std::vector<double> ax;
    rowDots(A, x, ax);
    for (Index i = 0; i < A.rows(); ++i) {
      const double v = ax[static_cast<std::size_t>(i)] - b[i];
      if (v > worst) {
        worst = v;
        q = i;
      }
    }
    if (q < 0) return true;
    thread_local VectorXd mu;
    mu.resize(n);
    mu = lu.transpose().solve(A.row(q).transpose());
    Index leave = -1;
    double ratio = std::numeric_limits<double>::infinity();
    const double mu_tol = 1e-12 * (1.0 + mu.lpNorm<Eigen::Infinity>());
    for (Index i = 0; i < n; ++i)
      if (mu[i] > mu_tol && lambda[i] / mu[i] < ratio) {
        ratio = lambda[i] / mu[i];
        leave = i;
      }
    if (leave < 0) return false;
    rows[static_cast<std::size_t>(leave)] = static_cast<int>(q);
  }
  return false;
}

bool primalSimplex(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                   double dtol, int max_steps, VectorXd& x, VectorXd& lambda) {
  const Index n = A.cols();
  if (static_cast<Index>(rows.size()) != n) return false;
  thread_local Eigen::PartialPivLU<MatrixXd> lu;  // decision 169: reused, no allocation per call
  // Per-thread buffers (decision 180): the same products as the temporaries they replace.
  thread_local std::vector<char> in_basis;
  thread_local VectorXd ax, d, unit;
  in_basis.assign(static_cast<std::size_t>(A.rows()), 0);
  for (int step = 0; step <= max_steps; ++step) {
    if (!factor(A, b, c, rows, lu, x, lambda)) return false;
    ax.resize(A.rows());
    ax.noalias() = A * x;
    ax -= b;
    if (ax.maxCoeff() > ptol) return false;
    Index leave = 0;
    lambda.minCoeff(&leave);
    if (lambda[leave] >= -dtol) return true;
    // Step direction d with A_B d = −e_leave: the leaving row becomes slack, the others stay tight;
    // cᵀd = −λ_leave > 0.
    unit.setZero(n);
    unit[leave] = -1.0;
    d.resize(n);
    d = lu.solve(unit);
    std::fill(in_basis.begin(), in_basis.end(), 0);
    for (int r : rows) in_basis[static_cast<std::size_t>(r)] = 1;
    Index enter = -1;
    double t_min = std::numeric_limits<double>::infinity();
    const double d_tol = 1e-12 * (1.0 + d.lpNorm<Eigen::Infinity>());
    thread_local std::vector<double> adv, axv;
    rowDots(A, d, adv);
    rowDots(A, x, axv);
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
    if (enter < 0) return false;
    rows[static_cast<std::size_t>(leave)] = static_cast<int>(enter);
  }
  return false;
}

}  // namespace tubewalk::design::detail
