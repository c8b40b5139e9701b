// Tube-aware gains (TubeLmiOptions, issue 13): the invariant-ellipsoid blocks give an ellipsoid
// that is robust positively invariant under W for every vertex, keep the certificate of (9), and
// shrink the minimal RPI set of the closed loop against the gains of (9) alone.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "tubewalk/design/certificate.hpp"
#include "tubewalk/design/lmi.hpp"
#include "tubewalk/design/sdp.hpp"

namespace tubewalk::design {
namespace {

/// Half-width in ±e_i of the minimal RPI set of e⁺ = Φ_v e + w, |w| ≤ w̄ under the one loop Φ
/// (a lower bound for any tube of that loop): Σ_k Σ_j |(Φᵏ)_{ij}| w̄_j.
VectorXd minimalRpiHalfWidths(const MatrixXd& Phi, const VectorXd& w) {
  VectorXd out = VectorXd::Zero(Phi.rows());
  MatrixXd Pk = MatrixXd::Identity(Phi.rows(), Phi.cols());
  for (int k = 0; k < 5000; ++k) {
    out += Pk.cwiseAbs() * w;
    Pk = Phi * Pk;
  }
  return out;
}

std::vector<LmiNode> twoVertexNode() {
  LmiNode nd;
  nd.id = 0;
  MatrixXd A1(2, 2), A2(2, 2), B(2, 1);
  A1 << 1, 0.1, 0, 1;
  A2 << 1, 0.12, 0, 0.98;
  B << 0.005, 0.1;
  nd.vertices = {{A1, B}, {A2, B}};
  nd.successors = {0};
  nd.L = MatrixXd::Identity(2, 2);
  nd.R = MatrixXd::Identity(1, 1) * 100.0;  // slow loop from (9) alone
  return {nd};
}

TEST(LmiTube, EllipsoidIsInvariantCertificateHoldsAndTubeShrinks) {
  const auto nodes = twoVertexNode();
  auto backend = makeCsdpBackend();
  LmiOptions plain;
  const LmiSolution s0 = solveLmi(nodes, plain, *backend);
  ASSERT_TRUE(s0.solved_point);
  ASSERT_TRUE(checkCertificate(nodes, s0.K, s0.P).worst.holds);

  TubeLmiOptions t;
  t.contraction = 0.8;
  t.state_error = Eigen::Vector2d(1.0, 1.0);
  const VectorXd w = Eigen::Vector2d(0.01, 0.01);
  t.disturbance = {w};
  const LmiSolution s1 = solveTubeGains(nodes, plain, t, *backend);
  ASSERT_TRUE(s1.solved_point) << s1.solver_status;
  ASSERT_EQ(s1.tube_E.size(), 1u);
  EXPECT_TRUE(checkCertificate(nodes, s1.K, s1.P).worst.holds) << checkCertificate(nodes, s1.K, s1.P).worst.worst_margin << " " << s1.solver_status;
  EXPECT_GT(s1.tube_scale, 0.0);
  EXPECT_LT(s1.tube_scale, 1.0);
  // The size the report's "SDP:" line prints: LMI (9)'s (k, j, vertex) blocks of 3n + m, and the
  // tube-aware gains' decrease blocks of n with both stages' blocks and variables (it said 0).
  EXPECT_EQ(s0.size.lmi_blocks, 2);
  EXPECT_EQ(s0.size.lmi_block_size, 7);
  EXPECT_EQ(s1.size.lmi_blocks, 2);
  EXPECT_EQ(s1.size.lmi_block_size, 2);
  EXPECT_GT(s1.size.blocks, s1.size.lmi_blocks);
  EXPECT_GT(s1.size.variables, 3);  // at least the two stages' symmetric 2 x 2 matrices
  EXPECT_GT(s1.size.dimension, 2 * 2);
  // Invariance: boundary points of ℰ under every vertex loop plus the corners of W stay in ℰ.
  const MatrixXd& E = s1.tube_E[0];
  EXPECT_LE(E(0, 0), s1.tube_scale * 1.0 * (1 + 1e-6));
  const MatrixXd Einv = E.inverse();
  const Eigen::LLT<MatrixXd> llt(E);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0.0;
  for (int s = 0; s < 2000; ++s) {
    VectorXd z(2);
    z << g(rng), g(rng);
    const VectorXd e = llt.matrixL() * z.normalized();  // eᵀ E⁻¹ e = 1
    for (const auto& v : nodes[0].vertices) {
      const MatrixXd Phi = v.A - v.B * s1.K[0];
      for (double a : {-1.0, 1.0})
        for (double b : {-1.0, 1.0}) {
          const VectorXd x = Phi * e + Eigen::Vector2d(a * w[0], b * w[1]);
          worst = std::max(worst, x.dot(Einv * x));
        }
    }
  }
  EXPECT_LE(worst, 1.0 + 1e-6);
  // The tube-aware gain gives a smaller minimal RPI set (both vertices) than (9) alone.
  for (const auto& v : nodes[0].vertices) {
    const VectorXd r0 = minimalRpiHalfWidths(v.A - v.B * s0.K[0], w);
    const VectorXd r1 = minimalRpiHalfWidths(v.A - v.B * s1.K[0], w);
    EXPECT_LT(r1.maxCoeff(), 0.8 * r0.maxCoeff()) << r0.transpose() << " vs " << r1.transpose();
  }
}

TEST(LmiTube, InvalidOptionsAreInputErrors) {
  const auto nodes = twoVertexNode();
  auto backend = makeCsdpBackend();
  TubeLmiOptions t;
  t.contraction = 1.0;
  t.state_error = Eigen::Vector2d(1.0, 1.0);
  t.disturbance = {Eigen::Vector2d(0.01, 0.01)};
  EXPECT_ANY_THROW((void)solveTubeGains(nodes, LmiOptions{}, t, *backend));
  t.contraction = 0.5;
  t.disturbance = {};
  EXPECT_ANY_THROW((void)solveTubeGains(nodes, LmiOptions{}, t, *backend));
}

}  // namespace
}  // namespace tubewalk::design
