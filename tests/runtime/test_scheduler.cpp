// Scheduler: stage indexing along the walk (P(k) = P_σ(k+N_H), hold at the end), Jacobians at
// the reference points against finite differences, and refusal of invalid walks.
#include <gtest/gtest.h>

#include <cmath>

#include "drone_fixture.hpp"
#include "matrix_compare.hpp"
#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/runtime/scheduler.hpp"

namespace tubewalk::test {
namespace {

using runtime::Scheduler;

TEST(Scheduler, IndexesTerminalPenaltyAtKPlusHorizonAndHoldsAtTheEnd) {
  const core::DesignArtifact d = lqrArtifact(3);
  // Walk 0 0 0 1 1 1 1 2 2 2 (10 samples), horizon 6.
  const std::vector<int> walk{0, 0, 0, 1, 1, 1, 1, 2, 2, 2};
  const Scheduler s(d, hoverReference(10, walk));
  ASSERT_EQ(s.horizon(), 6);
  ASSERT_EQ(s.length(), 10);
  for (long k = 0; k < 25; ++k) {
    const int sigma_k = walk[static_cast<std::size_t>(std::min(k, 9L))];
    const int sigma_kn = walk[static_cast<std::size_t>(std::min(k + 6, 9L))];
    EXPECT_EQ(s.nodeId(k), sigma_k) << "k = " << k;
    EXPECT_TRUE(matricesNear(s.gain(k), d.nodes[static_cast<std::size_t>(sigma_k)].K, 0.0)) << "k = " << k;
    EXPECT_TRUE(matricesNear(s.stateWeight(k), d.nodes[static_cast<std::size_t>(sigma_k)].L, 0.0));
    EXPECT_TRUE(matricesNear(s.inputWeight(k), d.nodes[static_cast<std::size_t>(sigma_k)].R, 0.0));
    // The fixture scales P of node j by (1 + 0.1 j): the penalty identifies the node.
    EXPECT_TRUE(matricesNear(s.terminalPenalty(k), d.nodes[static_cast<std::size_t>(sigma_kn)].P, 0.0))
        << "k = " << k << " expected P of node " << sigma_kn;
    EXPECT_EQ(s.sample(k), std::min<int>(static_cast<int>(k), 9));
    EXPECT_NEAR(s.time(k), static_cast<double>(k) * kSampleTime, 1e-12);
  }
  // Concrete values: at k = 1, P(k) is that of σ(7) = 2; at k = 0, σ(6) = 1.
  EXPECT_TRUE(matricesNear(s.terminalPenalty(1), d.nodes[2].P, 0.0));
  EXPECT_TRUE(matricesNear(s.terminalPenalty(0), d.nodes[1].P, 0.0));
  EXPECT_FALSE(matricesNear(s.terminalPenalty(0), d.nodes[0].P, 1e-9));
}

TEST(Scheduler, JacobiansAtReferencePointsMatchFiniteDifferencesOfTheDesignMap) {
  const core::DesignArtifact d = lqrArtifact(1);
  core::Reference r = hoverReference(5);
  // A reference that pitches and moves, so every sample has its own Jacobian.
  for (int k = 0; k < 5; ++k) {
    r.x[static_cast<std::size_t>(k)] << 0.1 * k, -0.05 * k, 0.3 * k - 0.4, 0.2 + 0.1 * k, -0.1 * k, 0.01 * k;
    r.u[static_cast<std::size_t>(k)] << 0.3 + 0.01 * k, 0.5 - 0.2 * k;
  }
  const Scheduler s(d, r);
  const core::CrazyflieLongitudinal model;
  const auto f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& u) {  // Euler, T_s
    Eigen::VectorXd xd(6);
    model.rhs(x, u, xd);
    return Eigen::VectorXd(x + kSampleTime * xd);
  };
  const double h = 1e-6;
  for (int k = 0; k < 8; ++k) {
    const int ks = std::min(k, 4);
    const Eigen::VectorXd& x = r.x[static_cast<std::size_t>(ks)];
    const Eigen::VectorXd& u = r.u[static_cast<std::size_t>(ks)];
    Eigen::MatrixXd A(6, 6), B(6, 2);
    for (int j = 0; j < 6; ++j) {
      Eigen::VectorXd xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      A.col(j) = (f(xp, u) - f(xm, u)) / (2 * h);
    }
    for (int j = 0; j < 2; ++j) {
      Eigen::VectorXd up = u, um = u;
      up[j] += h;
      um[j] -= h;
      B.col(j) = (f(x, up) - f(x, um)) / (2 * h);
    }
    EXPECT_TRUE(matricesNear(s.A(k), A, kFiniteDiffTol)) << "k = " << k;
    EXPECT_TRUE(matricesNear(s.B(k), B, kFiniteDiffTol)) << "k = " << k;
    EXPECT_TRUE(matricesNear(s.xRef(k), x, 0.0));
    EXPECT_TRUE(matricesNear(s.uRef(k), u, 0.0));
  }
  // Different samples, different Jacobians (the test would pass trivially otherwise).
  EXPECT_FALSE(matricesNear(s.A(0), s.A(3), 1e-6));
}

std::string errorOf(const core::DesignArtifact& d, const core::Reference& r) {
  try {
    const Scheduler s(d, r, "REF.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scheduler, RefusesAPairThatIsNotAnEdgeWithSampleAndPair) {
  const core::DesignArtifact d = lqrArtifact(3);  // edges 0->0, 0->1, 1->1, 1->2, 2->2
  const std::string msg = errorOf(d, hoverReference(5, {0, 1, 1, 0, 0}));
  EXPECT_NE(msg.find("REF.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sample 3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1 -> 0"), std::string::npos) << msg;
  const runtime::WalkError we = runtime::checkWalk(d, {0, 0, 2});
  EXPECT_FALSE(we.valid);
  EXPECT_EQ(we.sample, 2);
  EXPECT_EQ(we.pair, std::make_pair(0, 2));
  EXPECT_TRUE(runtime::checkWalk(d, {0, 0, 1, 1, 2, 2}).valid);
}

TEST(Scheduler, RefusesAnUnknownNode) {
  const core::DesignArtifact d = lqrArtifact(2);
  const std::string msg = errorOf(d, hoverReference(4, {0, 1, 7, 7}));
  EXPECT_NE(msg.find("sample 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("node 7"), std::string::npos) << msg;
  const runtime::WalkError we = runtime::checkWalk(d, {5});
  EXPECT_FALSE(we.valid);
  EXPECT_EQ(we.sample, 0);
}

TEST(Scheduler, RefusesMismatchedNamesSpacingAndMatrixSizes) {
  core::DesignArtifact d = lqrArtifact(1);
  core::Reference r = hoverReference(3);
  r.state_names[1] = "altitude";
  EXPECT_NE(errorOf(d, r).find("state names"), std::string::npos);
  r = hoverReference(3);
  r.t[2] = 0.1;
  EXPECT_NE(errorOf(d, r).find("spaced"), std::string::npos) << errorOf(d, r);
  r = hoverReference(3);
  d.nodes[0].K = Eigen::MatrixXd::Zero(2, 5);
  EXPECT_NE(errorOf(d, r).find("nodes[0].K"), std::string::npos) << errorOf(d, r);
}

}  // namespace
}  // namespace tubewalk::test
