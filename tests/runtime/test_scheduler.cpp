// Scheduler: stage indexing along the walk (P(k) = P_σ(k+N_H), hold at the end), Jacobians at
// the reference points against finite differences, and refusal of invalid walks.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <utility>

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

TEST(Scheduler, AddsTheNodesPlantCorrectionAtEveryReferencePoint) {
  // Decision 106: [A B](ref) = design-map Jacobian + Σ φ_j C_j, φ = (1, p(x, u), u).
  core::DesignArtifact d = lqrArtifact(1);
  core::Reference r = hoverReference(3);
  r.x[1] << 0.0, 0.0, 0.2, 0.1, -0.05, 0.0;
  r.u[1] << 0.35, 0.7;
  const core::CrazyflieLongitudinal model;
  const auto par = model.affineJacobian();
  ASSERT_TRUE(par.has_value());
  const Eigen::Index n = 6, m = 2, k = 1 + par->count() + m;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(k * n, n + m);
  C(0 * n + 0, 2) = 1e-3;             // constant term on dx+/dtheta
  C(1 * n + 3, 2) = 2e-3;             // cos(theta) term on dv_f+/dtheta
  C((1 + par->count() + 1) * n + 4, 2) = 5e-3;  // omega term on dv_u+/dtheta
  const Scheduler plain(d, r);
  d.nodes[0].jacobian_correction = C;
  const Scheduler corrected(d, r);
  for (int s = 0; s < 3; ++s) {
    const Eigen::VectorXd& x = r.x[static_cast<std::size_t>(s)];
    const Eigen::VectorXd& u = r.u[static_cast<std::size_t>(s)];
    Eigen::MatrixXd dA = corrected.A(s) - plain.A(s);
    EXPECT_NEAR(dA(0, 2), 1e-3, 1e-15);
    EXPECT_NEAR(dA(3, 2), 2e-3 * std::cos(x[2]), 1e-15);
    EXPECT_NEAR(dA(4, 2), 5e-3 * u[1], 1e-15);
    dA(0, 2) = dA(3, 2) = dA(4, 2) = 0.0;
    EXPECT_EQ(dA.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_TRUE(matricesNear(corrected.B(s), plain.B(s), 0.0));
  }
  // A correction of the wrong size is refused with its field.
  d.nodes[0].jacobian_correction = Eigen::MatrixXd::Zero(n, n + m);
  try {
    const Scheduler bad(d, r, "REF.csv");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nodes[0].jacobian_correction.C"), std::string::npos) << e.what();
  }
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

// ---- Weight schedule (docs/decisions.md 41) ----

/// Phase 0 from 0 s: L as designed, R × 0.1 (tracking-accurate); phase 1 from `start` with a
/// `ramp`: L × 0.2, R as designed (input-gentle).
runtime::WeightSchedule twoPhases(double start, double ramp) {
  runtime::WeightSchedule ws;
  ws.ramp = ramp;
  ws.file = "mission.yaml";
  runtime::WeightPhase a, b;
  a.name = "accurate";
  a.state_factor = Eigen::VectorXd::Ones(6);
  a.input_factor = Eigen::VectorXd::Constant(2, 0.1);
  a.line = 3;
  b.name = "gentle";
  b.start = start;
  b.state_factor = Eigen::VectorXd::Constant(6, 0.2);
  b.input_factor = Eigen::VectorXd::Ones(2);
  b.line = 7;
  ws.phases = {a, b};
  return ws;
}

std::string scheduleError(const core::DesignArtifact& d, const core::Reference& r, const runtime::WeightSchedule& ws) {
  try {
    const Scheduler s(d, r, "REF.csv", ws);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SchedulerWeights, RampsSmoothlyFromOnePhaseToTheNextAtTheRightSamples) {
  const core::DesignArtifact d = lqrArtifact(2);
  std::vector<int> walk(30, 0);
  for (std::size_t k = 12; k < walk.size(); ++k) walk[k] = 1;
  // Phase 1 from 0.4 s = sample 10, ramp 0.2 s = 5 samples: blended at samples 10..14.
  const Scheduler s(d, hoverReference(30, walk), "REF.csv", twoPhases(0.4, 0.2));
  const Eigen::MatrixXd L = stageL(), R = stageR();
  double previous_s = 0.0;
  for (long k = 0; k < 40; ++k) {
    const long ks = std::min(k, 29L);
    double blend = 1.0;  // of phase 1 over phase 0
    int phase = 0;
    if (ks >= 10) {
      phase = 1;
      const double tau = std::min(1.0, static_cast<double>(ks - 10) / 5.0);
      blend = tau * tau * (3.0 - 2.0 * tau);
    }
    const double fx = phase == 0 ? 1.0 : (1.0 - blend) * 1.0 + blend * 0.2;
    const double fu = phase == 0 ? 0.1 : (1.0 - blend) * 0.1 + blend * 1.0;
    EXPECT_EQ(s.phase(k), phase) << "k = " << k;
    EXPECT_NEAR(s.blend(k), blend, 1e-12) << "k = " << k;
    EXPECT_TRUE(matricesNear(s.stateWeight(k), fx * L, 1e-12)) << "k = " << k << "\n" << s.stateWeight(k);
    EXPECT_TRUE(matricesNear(s.inputWeight(k), fu * R, 1e-12)) << "k = " << k << "\n" << s.inputWeight(k);
    if (phase == 1) {
      EXPECT_GE(s.blend(k), previous_s) << "the ramp is monotone";
      previous_s = s.blend(k);
    }
  }
  // Concrete samples: last of phase 0, start of the ramp (still phase 0's weights), mid ramp, end.
  EXPECT_TRUE(matricesNear(s.inputWeight(9), 0.1 * R, 1e-12));
  EXPECT_TRUE(matricesNear(s.inputWeight(10), 0.1 * R, 1e-12));
  EXPECT_NEAR(s.blend(12), 0.352, 1e-12);  // τ = 0.4: 0.16 · 2.2
  EXPECT_TRUE(matricesNear(s.stateWeight(15), 0.2 * L, 1e-12));
  EXPECT_NE(s.stateWeight(11)(0, 0), s.stateWeight(12)(0, 0));
}

TEST(SchedulerWeights, EveryScheduledWeightLiesBelowTheDesignsWeightOfItsNode) {
  core::DesignArtifact d = lqrArtifact(2);
  // A non-diagonal L on node 1: the scaled D L D must still be checked, and pass here.
  d.nodes[1].L(0, 1) = d.nodes[1].L(1, 0) = 2.0;
  std::vector<int> walk(30, 0);
  for (std::size_t k = 15; k < walk.size(); ++k) walk[k] = 1;
  const Scheduler s(d, hoverReference(30, walk), "REF.csv", twoPhases(0.4, 0.4));
  for (long k = 0; k < 30; ++k) {
    const core::NodeDesign& nd = s.node(k);
    for (const auto& [W, Wd] : {std::pair{s.stateWeight(k), nd.L}, std::pair{s.inputWeight(k), nd.R}}) {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> gap(Wd - W), own(W);
      EXPECT_GE(gap.eigenvalues().minCoeff(), -1e-12) << "k = " << k;
      EXPECT_GT(own.eigenvalues().minCoeff(), 0.0) << "k = " << k << ": the weight stays positive definite";
    }
  }
}

TEST(SchedulerWeights, RefusesAFactorAboveOneOrNotPositiveNamingFileLineAndRule) {
  const core::DesignArtifact d = lqrArtifact(1);
  const core::Reference r = hoverReference(30);
  runtime::WeightSchedule ws = twoPhases(0.4, 0.2);
  ws.phases[1].input_factor[0] = 1.5;
  std::string msg = scheduleError(d, r, ws);
  EXPECT_NE(msg.find("mission.yaml:7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stage_weights.phases[1].input[0]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1.5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(0, 1]"), std::string::npos) << msg;
  EXPECT_THROW(ws.validate(6, 2), InputError);
  ws = twoPhases(0.4, 0.2);
  ws.phases[0].state_factor[2] = 0.0;
  msg = scheduleError(d, r, ws);
  EXPECT_NE(msg.find("phases[0].state[2]"), std::string::npos) << msg;
  ws = twoPhases(0.4, 0.2);
  EXPECT_NO_THROW(ws.validate(6, 2));
}

TEST(SchedulerWeights, RefusesANonDiagonalWeightThatScalingWouldRaise) {
  core::DesignArtifact d = lqrArtifact(1);
  // L = [1 0.9; 0.9 1] in (x, z): scaling z by 0.01 gives L − D L D indefinite (det < 0).
  d.nodes[0].L.topLeftCorner(2, 2) << 1.0, 0.9, 0.9, 1.0;
  runtime::WeightSchedule ws = twoPhases(0.4, 0.2);
  ws.phases[1].state_factor << 1.0, 0.01, 1.0, 1.0, 1.0, 1.0;
  const std::string msg = scheduleError(d, hoverReference(30), ws);
  EXPECT_NE(msg.find("phases[1].state"), std::string::npos) << msg;
  EXPECT_NE(msg.find("node 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must not exceed"), std::string::npos) << msg;
}

TEST(SchedulerWeights, RefusesBadTimingOfPhases) {
  const core::DesignArtifact d = lqrArtifact(1);
  const core::Reference r = hoverReference(30);  // 29 · 0.04 = 1.16 s long
  EXPECT_NE(scheduleError(d, r, twoPhases(2.0, 0.2)).find("before the end of the reference"), std::string::npos);
  EXPECT_NE(scheduleError(d, r, twoPhases(0.1, 0.2)).find("at least the ramp"), std::string::npos);
  runtime::WeightSchedule ws = twoPhases(0.4, 0.2);
  ws.phases[0].start = 0.1;
  EXPECT_NE(scheduleError(d, r, ws).find("first phase must start at 0"), std::string::npos);
  ws = twoPhases(0.4, -1.0);
  EXPECT_NE(scheduleError(d, r, ws).find("ramp"), std::string::npos);
  // Ramp 0 switches at the phase start.
  const Scheduler s(d, r, "REF.csv", twoPhases(0.4, 0.0));
  EXPECT_TRUE(matricesNear(s.inputWeight(9), 0.1 * stageR(), 1e-12));
  EXPECT_TRUE(matricesNear(s.inputWeight(10), stageR(), 1e-12));
}

TEST(SchedulerWeights, WithoutAScheduleTheDesignsWeightsApply) {
  const core::DesignArtifact d = lqrArtifact(1);
  const Scheduler s(d, hoverReference(5));
  EXPECT_TRUE(s.weightSchedule().empty());
  EXPECT_EQ(&s.stateWeight(3), &s.node(3).L);
  EXPECT_EQ(s.phase(3), 0);
  EXPECT_EQ(s.blend(3), 1.0);
}

}  // namespace
}  // namespace tubewalk::test
