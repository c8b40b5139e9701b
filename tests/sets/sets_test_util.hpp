#pragma once
/// Helpers of the tube-set tests: a discrete LQR by Riccati iteration and samplers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/lp_glpk.hpp"

namespace tubewalk::test {

/// K (m×n) of the infinite-horizon discrete LQR for u = −K x, and the Riccati solution P.
inline Eigen::MatrixXd dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                            const Eigen::MatrixXd& R, Eigen::MatrixXd* P_out = nullptr) {
  Eigen::MatrixXd P = Q;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::MatrixXd S = R + B.transpose() * P * B;
    const Eigen::MatrixXd Kk = S.ldlt().solve(B.transpose() * P * A);
    const Eigen::MatrixXd Pn = Q + A.transpose() * P * (A - B * Kk);
    const double d = (Pn - P).lpNorm<Eigen::Infinity>();
    P = 0.5 * (Pn + Pn.transpose());
    if (d < 1e-13 * (1.0 + P.lpNorm<Eigen::Infinity>())) break;
  }
  if (P_out) *P_out = P;
  return (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
}

/// Uniform point of an H-polytope by rejection from its bounding box (nullopt-free: asserts).
inline Eigen::VectorXd samplePolytope(const core::HPolytope& S, const core::Box& bbox, std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Eigen::VectorXd x(bbox.dim());
  for (int tries = 0; tries < 1000000; ++tries) {
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = bbox.lower[i] + uni(rng) * (bbox.upper[i] - bbox.lower[i]);
    if (S.contains(x)) return x;
  }
  ADD_FAILURE() << "rejection sampling failed";
  return x;
}

/// Uniform point of a box.
inline Eigen::VectorXd sampleBox(const core::Box& b, std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Eigen::VectorXd x(b.dim());
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = b.lower[i] + uni(rng) * (b.upper[i] - b.lower[i]);
  return x;
}

}  // namespace tubewalk::test
