#include "vertex_lp.hpp"

#include <Eigen/LU>
#include <limits>

namespace tubewalk::design::detail {
namespace {

/// Factors A_B and solves x = A_B⁻¹b_B, λ = A_B⁻ᵀc. False on a singular or non-finite basis
/// (the residual of A_Bᵀλ = c shows near-singularity).
bool factor(const MatrixXd& A, const VectorXd& b, const VectorXd& c, const std::vector<int>& rows,
            Eigen::PartialPivLU<MatrixXd>& lu, VectorXd& x, VectorXd& lambda) {
  const Index n = A.cols();
  MatrixXd AB(n, n);
  VectorXd bB(n);
  for (Index i = 0; i < n; ++i) {
    AB.row(i) = A.row(rows[static_cast<std::size_t>(i)]);
    bB[i] = b[rows[static_cast<std::size_t>(i)]];
  }
  lu.compute(AB);
  lambda = lu.transpose().solve(c);
  x = lu.solve(bB);
  if (!lambda.allFinite() || !x.allFinite()) return false;
  return (AB.transpose() * lambda - c).lpNorm<Eigen::Infinity>() <= 1e-11 * (1.0 + c.lpNorm<Eigen::Infinity>()) &&
         (AB * x - bB).lpNorm<Eigen::Infinity>() <= 1e-11 * (1.0 + bB.lpNorm<Eigen::Infinity>());
}

}  // namespace

bool dualSimplex(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                 int max_steps, VectorXd& x, VectorXd& lambda) {
  const Index n = A.cols();
  if (static_cast<Index>(rows.size()) != n) return false;
  Eigen::PartialPivLU<MatrixXd> lu(n);
  for (int step = 0; step <= max_steps; ++step) {
    if (!factor(A, b, c, rows, lu, x, lambda) || lambda.minCoeff() < 0.0) return false;
    Index q = -1;
    double worst = ptol;
    for (Index i = 0; i < A.rows(); ++i) {
      const double v = A.row(i).dot(x) - b[i];
      if (v > worst) {
        worst = v;
        q = i;
      }
    }
    if (q < 0) return true;
    const VectorXd mu = lu.transpose().solve(A.row(q).transpose());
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
  Eigen::PartialPivLU<MatrixXd> lu(n);
  std::vector<char> in_basis(static_cast<std::size_t>(A.rows()), 0);
  for (int step = 0; step <= max_steps; ++step) {
    if (!factor(A, b, c, rows, lu, x, lambda)) return false;
    if ((A * x - b).maxCoeff() > ptol) return false;
    Index leave = 0;
    lambda.minCoeff(&leave);
    if (lambda[leave] >= -dtol) return true;
    // Step direction d with A_B d = −e_leave: the leaving row becomes slack, the others stay tight;
    // cᵀd = −λ_leave > 0.
    const VectorXd d = lu.solve(-VectorXd::Unit(n, leave));
    std::fill(in_basis.begin(), in_basis.end(), 0);
    for (int r : rows) in_basis[static_cast<std::size_t>(r)] = 1;
    Index enter = -1;
    double t_min = std::numeric_limits<double>::infinity();
    const double d_tol = 1e-12 * (1.0 + d.lpNorm<Eigen::Infinity>());
    for (Index i = 0; i < A.rows(); ++i) {
      if (in_basis[static_cast<std::size_t>(i)] != 0) continue;
      const double ad = A.row(i).dot(d);
      if (ad <= d_tol) continue;
      const double t = std::max(0.0, b[i] - A.row(i).dot(x)) / ad;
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
