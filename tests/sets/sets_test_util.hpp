#pragma once
/// Helpers of the tube-set tests: a discrete LQR by Riccati iteration and samplers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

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

/// Two nodes with two vertex loops each and a common certified template RPI tube (as the drone's
/// multi-node problems have): the input of scaledTubeTerminalSets and of the switched-RPI test.
struct TwoNodeTube {
  std::vector<std::vector<Eigen::MatrixXd>> loops;
  std::vector<core::Box> W;
  core::HPolytope Z;
};

inline TwoNodeTube makeTwoNodeTube(design::GlpkLpSolver& lp) {
  Eigen::MatrixXd A1(2, 2), A2(2, 2), B(2, 1);
  A1 << 1, 0.1, 0, 1;
  A2 << 1, 0.1, -0.05, 0.98;
  B << 0.005, 0.1;
  const Eigen::MatrixXd Q = Eigen::Matrix2d::Identity(), R = Eigen::MatrixXd::Identity(1, 1);
  Eigen::MatrixXd P1, P2;
  const Eigen::MatrixXd K1 = dlqr(A1, B, Q, R, &P1), K2 = dlqr(A2, B, Q, R, &P2);
  TwoNodeTube t;
  t.loops = {{A1 - B * K1, 1.02 * A1 - B * K1}, {A2 - B * K2, 0.99 * A2 - B * K2}};
  t.W = {core::Box::symmetric(Eigen::Vector2d(0.01, 0.02)), core::Box::symmetric(Eigen::Vector2d(0.02, 0.01))};
  const Eigen::MatrixXd T = design::templateDirections(2, {K1, K2}, {P1, P2}, {});
  std::vector<Eigen::VectorXd> w(2, Eigen::VectorXd(T.rows()));
  for (int i = 0; i < 2; ++i)
    for (Eigen::Index j = 0; j < T.rows(); ++j) w[static_cast<std::size_t>(i)][j] = t.W[static_cast<std::size_t>(i)].support(T.row(j).transpose());
  const design::RpiResult r = design::templateRpi(T, t.loops, w, 500, 0.05, lp);
  EXPECT_TRUE(r.certified) << r.message;
  t.Z = r.set;
  return t;
}

}  // namespace tubewalk::test
