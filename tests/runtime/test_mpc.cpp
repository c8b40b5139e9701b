// Tube MPC step: the QP it builds (stage data along the walk, ΔU₋ moving with u_ref, tube start
// sign, terminal modes), the law (11), agreement with LQR where the constraints are inactive,
// NaN refusal, fallback to the saturated auxiliary law, untightened boxes without sets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "drone_fixture.hpp"
#include "matrix_compare.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/runtime/mpc.hpp"

namespace tubewalk::test {
namespace {

using runtime::Scheduler;
using runtime::StepStatus;
using runtime::TubeMpc;

constexpr double kLawTol = 1e-12;
constexpr double kQpTol = 1e-5;  // solution-level agreement at KKT tolerance 1e-6..1e-8

Eigen::VectorXd smallError() { return (Eigen::VectorXd(6) << 0.02, -0.03, 0.01, 0.02, -0.01, 0.005).finished(); }

TEST(TubeMpc, BuildsTheStageDataAlongTheWalk) {
  core::DesignArtifact d = lqrArtifact(3, true, core::TerminalMode::kSet);
  const std::vector<int> walk{0, 0, 1, 1, 1, 1, 1, 2, 2, 2};
  core::Reference r = hoverReference(10, walk);
  for (int k = 0; k < 10; ++k) r.u[static_cast<std::size_t>(k)][0] += 0.01 * k;  // u_ref varies
  d.nodes[2].terminal_set = core::HPolytope::fromBox(core::Box::symmetric(0.5 * stateErrorBound()));
  TubeMpc mpc(Scheduler(d, r));
  const long k = 2;
  ASSERT_TRUE(mpc.buildQp(k, r.x[2] + smallError()));
  const auto& qp = mpc.qp();
  const Eigen::VectorXd t = d.sets.input_tightening;
  for (int i = 0; i < 6; ++i) {
    const long ki = k + i;
    const std::size_t s = static_cast<std::size_t>(i);
    const core::NodeDesign& nd = d.nodes[static_cast<std::size_t>(walk[static_cast<std::size_t>(std::min(ki, 9L))])];
    EXPECT_TRUE(matricesNear(qp.L[s], nd.L, 0.0));
    EXPECT_TRUE(matricesNear(qp.R[s], nd.R, 0.0));
    EXPECT_TRUE(matricesNear(qp.A[s], mpc.scheduler().A(ki), 0.0));
    // ΔU₋(k+i) = U ⊖ margins − u_ref(k+i): absolute limits moving with the reference.
    const Eigen::VectorXd& ur = r.u[static_cast<std::size_t>(std::min(ki, 9L))];
    EXPECT_TRUE(matricesNear(qp.ulo[s], d.sets.input_limits.lower + t.head(2) - ur, kTightTol));
    EXPECT_TRUE(matricesNear(qp.uhi[s], d.sets.input_limits.upper - t.tail(2) - ur, kTightTol));
  }
  // P(k) = P_σ(k+6) = P of node 2, X_f of node 2.
  EXPECT_TRUE(matricesNear(qp.P, d.nodes[2].P, 0.0));
  EXPECT_EQ(qp.terminal, runtime::TerminalKind::kPolytope);
  EXPECT_EQ(qp.n_terminal, 12);
  EXPECT_TRUE(matricesNear(qp.hf.head(12), d.nodes[2].terminal_set.h, 0.0));
  // ΔX₋ on every stage.
  EXPECT_TRUE(matricesNear(qp.xhi[6], stateErrorBound() - tubeBound(), kTightTol));
  // Tube start: H0 (x̄_0 − Δx) ≤ h0 with H0 = −H_Z, e0 = Δx.
  EXPECT_EQ(qp.start, runtime::StartKind::kPolytope);
  EXPECT_TRUE(matricesNear(qp.e0, smallError(), kTightTol));
  EXPECT_TRUE(matricesNear(qp.H0.topRows(12), -d.sets.rpi.H, 0.0));
}

TEST(TubeMpc, PerNodeTubesGiveEachStageItsNodesBoxAndTheStartItsNodesTube) {
  core::DesignArtifact d = lqrArtifact(3, true, core::TerminalMode::kNone);
  makePerNodeTubes(d);
  const std::vector<int> walk{0, 0, 1, 1, 1, 2, 2, 2, 2, 2};
  const core::Reference r = hoverReference(10, walk);
  TubeMpc mpc(Scheduler(d, r));
  for (long k : {0L, 1L, 2L, 4L, 6L}) {
    ASSERT_TRUE(mpc.buildQp(k, r.x[static_cast<std::size_t>(k)] + smallError()));
    const auto& qp = mpc.qp();
    for (int i = 0; i <= 6; ++i) {
      const int node = walk[static_cast<std::size_t>(std::min(k + i, 9L))];
      const double f = 1.0 + 0.5 * node;
      SCOPED_TRACE("k " + std::to_string(k) + ", stage " + std::to_string(i) + ", node " + std::to_string(node));
      EXPECT_TRUE(matricesNear(qp.xhi[static_cast<std::size_t>(i)], stateErrorBound() - f * tubeBound(), kTightTol));
      EXPECT_TRUE(matricesNear(qp.xlo[static_cast<std::size_t>(i)], -(stateErrorBound() - f * tubeBound()), kTightTol));
    }
    // Δx − x̄_0 ∈ Z_σ(k): the common rows, the offsets of the node at stage 0.
    const int n0 = walk[static_cast<std::size_t>(k)];
    EXPECT_EQ(qp.n_start, 12);
    EXPECT_TRUE(matricesNear(qp.H0.topRows(12), -d.sets.rpi.H, 0.0));
    EXPECT_TRUE(matricesNear(qp.h0.head(12), d.nodes[static_cast<std::size_t>(n0)].tube_offsets, 0.0)) << "k " << k;
  }
  // A per-node design with a node's offsets missing is refused at setup.
  core::DesignArtifact bad = d;
  bad.nodes[1].tube_offsets.resize(3);
  EXPECT_THROW(TubeMpc(Scheduler(bad, r)), InputError);
}

TEST(TubeMpc, StagesTakeTheScheduledWeightsOfTheirAbsoluteSample) {
  const core::DesignArtifact d = lqrArtifact(1, true);
  runtime::WeightSchedule ws;
  ws.ramp = 0.2;  // 5 samples
  runtime::WeightPhase a, b;
  a.input_factor = Eigen::VectorXd::Constant(2, 0.1);
  b.start = 0.4;  // sample 10
  b.state_factor = Eigen::VectorXd::Constant(6, 0.2);
  ws.phases = {a, b};
  TubeMpc mpc(Scheduler(d, hoverReference(30), "REF.csv", ws));
  const Scheduler& s = mpc.scheduler();
  for (long k : {0L, 7L, 9L, 12L, 25L}) {
    ASSERT_TRUE(mpc.buildQp(k, smallError()));
    for (int i = 0; i < 6; ++i) {
      EXPECT_TRUE(matricesNear(mpc.qp().L[static_cast<std::size_t>(i)], s.stateWeight(k + i), 0.0)) << k << "+" << i;
      EXPECT_TRUE(matricesNear(mpc.qp().R[static_cast<std::size_t>(i)], s.inputWeight(k + i), 0.0)) << k << "+" << i;
    }
  }
  // At k = 7 the horizon crosses the ramp: stage 0 (sample 7) has phase 0's R, stage 5 (sample
  // 12) a blended one; the terminal penalty stays the design's.
  ASSERT_TRUE(mpc.buildQp(7, smallError()));
  EXPECT_TRUE(matricesNear(mpc.qp().R[0], 0.1 * stageR(), 1e-12));
  EXPECT_GT(mpc.qp().R[5](0, 0), 0.1 * stageR()(0, 0) + 1.0);
  EXPECT_LT(mpc.qp().L[5](0, 0), stageL()(0, 0) - 1.0);
  EXPECT_TRUE(matricesNear(mpc.qp().P, d.nodes[0].P, 0.0));
  // The step solves with them.
  Eigen::VectorXd u(2);
  const runtime::StepResult r = mpc.step(12, hoverReference(1).x[0] + smallError(), u);
  EXPECT_TRUE(r.status == StepStatus::kOptimal || r.status == StepStatus::kSuboptimal) << toString(r.status);
}

TEST(TubeMpc, WrapsAngleErrors) {
  const core::DesignArtifact d = lqrArtifact(1);
  core::Reference r = hoverReference(3);
  r.x[0][2] = 3.1;  // reference pitch near +π
  TubeMpc mpc(Scheduler(d, r));
  Eigen::VectorXd x = r.x[0];
  x[2] = -3.1;  // measured near −π: the error is +0.083, not −6.2
  ASSERT_TRUE(mpc.buildQp(0, x));
  EXPECT_NEAR(mpc.error()[2], 2.0 * std::numbers::pi - 6.2, 1e-12);
}

TEST(TubeMpc, FixedStartWithoutActiveConstraintsReproducesTheLqrLaw) {
  // With x̄_0 = Δx, P the DARE solution and L, R the LQR weights on LTI hover dynamics, the
  // unconstrained finite-horizon optimum is ū_0 = −K Δx: the law gives u_ref − K Δx.
  core::DesignArtifact d = lqrArtifact(1, false, core::TerminalMode::kNone);
  TubeMpc mpc(Scheduler(d, hoverReference(20)));
  Eigen::VectorXd u(2);
  const Eigen::VectorXd x = smallError();
  const runtime::StepResult res = mpc.step(0, x, u);
  ASSERT_EQ(res.status, StepStatus::kOptimal) << runtime::toString(res.qp_status);
  EXPECT_TRUE(res.untightened);
  const Eigen::VectorXd u_lqr = hoverInput() - d.nodes[0].K * x;
  EXPECT_TRUE(matricesNear(u, u_lqr, kQpTol)) << u.transpose() << " vs " << u_lqr.transpose();
  EXPECT_TRUE(matricesNear(mpc.solution().x[0], x, kQpTol));
}

TEST(TubeMpc, AppliesLaw11WithTheTubeStartInsideZx) {
  const core::DesignArtifact d = lqrArtifact(1, true, core::TerminalMode::kSet);
  TubeMpc mpc(Scheduler(d, hoverReference(20)));
  Eigen::VectorXd u(2);
  Eigen::VectorXd x = smallError();
  x[1] = 0.2;  // altitude offset
  const runtime::StepResult res = mpc.step(0, x, u);
  ASSERT_TRUE(res.status == StepStatus::kOptimal || res.status == StepStatus::kSuboptimal);
  const auto& sol = mpc.solution();
  // Δx − x̄*_0 ∈ Z_x (box of half-widths tubeBound()).
  const Eigen::VectorXd z = x - sol.x[0];
  EXPECT_TRUE((z.cwiseAbs().array() <= tubeBound().array() + 1e-6).all()) << z.transpose();
  // u = sat(u_ref + ū*_0 − K (Δx − x̄*_0)).
  Eigen::VectorXd expected = hoverInput() + sol.u[0] - d.nodes[0].K * z;
  expected = expected.cwiseMax(d.sets.input_limits.lower).cwiseMin(d.sets.input_limits.upper);
  EXPECT_TRUE(matricesNear(u, expected, kLawTol));
  // ū*_i ∈ ΔU₋: absolute limits minus margins.
  for (const auto& ui : sol.u) {
    const Eigen::VectorXd abs_u = hoverInput() + ui;
    EXPECT_TRUE((abs_u.array() <= (d.sets.input_limits.upper - d.sets.input_tightening.tail(2)).array() + 1e-6).all());
    EXPECT_TRUE((abs_u.array() >= (d.sets.input_limits.lower + d.sets.input_tightening.head(2)).array() - 1e-6).all());
  }
}

TEST(TubeMpc, SoftTerminalModeIsPassedToTheQp) {
  core::DesignArtifact d = lqrArtifact(1, true, core::TerminalMode::kSoft);
  d.mpc.soft_l1 = 7.0;
  d.mpc.soft_l2 = 11.0;
  TubeMpc mpc(Scheduler(d, hoverReference(20)));
  ASSERT_TRUE(mpc.buildQp(0, smallError()));
  EXPECT_EQ(mpc.qp().terminal, runtime::TerminalKind::kSoftEquality);
  EXPECT_DOUBLE_EQ(mpc.qp().zl[3], 7.0);
  EXPECT_DOUBLE_EQ(mpc.qp().zq[3], 22.0);  // ρ₂ s² = ½ (2ρ₂) s²
  Eigen::VectorXd u(2);
  const auto res = mpc.step(0, smallError(), u);
  EXPECT_TRUE(res.status == StepStatus::kOptimal || res.status == StepStatus::kSuboptimal);
}

TEST(TubeMpc, TerminalSetModeWithoutXfIsFlagged) {
  core::DesignArtifact d = lqrArtifact(1, true, core::TerminalMode::kSet);
  d.nodes[0].terminal_set = core::HPolytope();
  TubeMpc mpc(Scheduler(d, hoverReference(20)));
  Eigen::VectorXd u(2);
  const auto res = mpc.step(0, smallError(), u);
  EXPECT_TRUE(res.no_terminal_set);
  EXPECT_EQ(mpc.qp().terminal, runtime::TerminalKind::kNone);
}

TEST(TubeMpc, RefusesNonFiniteMeasurements) {
  const core::DesignArtifact d = lqrArtifact(1);
  TubeMpc mpc(Scheduler(d, hoverReference(20)));
  Eigen::VectorXd u(2);
  ASSERT_NE(mpc.step(0, smallError(), u).status, StepStatus::kInvalidMeasurement);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    Eigen::VectorXd x = smallError();
    x[4] = bad;
    const runtime::StepResult res = mpc.step(1, x, u);
    EXPECT_EQ(res.status, StepStatus::kInvalidMeasurement);
    EXPECT_TRUE(u.allFinite());
    EXPECT_TRUE(matricesNear(u, hoverInput(), 0.0));  // feedforward only
    EXPECT_TRUE(mpc.error().allFinite());             // nothing of x kept
  }
  // The next valid measurement is served normally.
  const auto res = mpc.step(2, smallError(), u);
  EXPECT_TRUE(res.status == StepStatus::kOptimal || res.status == StepStatus::kSuboptimal);
  EXPECT_TRUE(u.allFinite());
}

TEST(TubeMpc, FallsBackToTheSaturatedAuxiliaryLawWhenTheQpIsNotUsable) {
  const core::DesignArtifact d = lqrArtifact(1);
  TubeMpc mpc(Scheduler(d, hoverReference(20)));
  // 2 m altitude error: the tube start |Δz − z̄_0| ≤ 0.01 and |z̄_0| ≤ 0.49 cannot both hold.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  x[1] = 2.0;
  x[3] = 0.05;
  Eigen::VectorXd u(2);
  const runtime::StepResult res = mpc.step(0, x, u);
  EXPECT_EQ(res.status, StepStatus::kFallback) << runtime::toString(res.qp_status);
  EXPECT_FALSE(runtime::isUsable(res.qp_status));
  Eigen::VectorXd aux = hoverInput() - d.nodes[0].K * x;
  const Eigen::VectorXd sat = aux.cwiseMax(d.sets.input_limits.lower).cwiseMin(d.sets.input_limits.upper);
  EXPECT_TRUE(matricesNear(u, sat, kLawTol));
  EXPECT_TRUE(res.saturated);  // a 2 m error saturates the thrust
  // And back to the QP once the error is inside the constraints.
  const auto ok = mpc.step(1, smallError(), u);
  EXPECT_TRUE(ok.status == StepStatus::kOptimal || ok.status == StepStatus::kSuboptimal);
}

/// The 2 m altitude error of the fallback test: the tube start cannot hold, the QP is infeasible.
Eigen::VectorXd farState() {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  x[1] = 2.0;
  x[3] = 0.05;
  return x;
}

TEST(TubeMpc, FallbackWithTubeSetsStaysInTheAppliedInputBoxAroundTheReference) {
  // With sets, W assumes |u − u_ref| ∈ ΔU (sets.input_error): the fallback clamps to U ∩ (u_ref ⊕ ΔU).
  core::DesignArtifact d = lqrArtifact(1);
  Eigen::VectorXd du(2);
  du << 0.05, 0.6;
  d.sets.input_error = core::Box::symmetric(du);
  core::Reference r = hoverReference(20);
  for (auto& u : r.u) u[0] += 0.02;  // u_ref off the node centre: the box moves with the reference
  TubeMpc mpc(Scheduler(d, r));
  Eigen::VectorXd u(2);
  const Eigen::VectorXd x = farState();
  const runtime::StepResult res = mpc.step(0, x, u);
  ASSERT_EQ(res.status, StepStatus::kFallback) << runtime::toString(res.qp_status);
  const Eigen::VectorXd aux = r.u[0] - d.nodes[0].K * x;
  // The unclamped law leaves ΔU (and U for the thrust): the test needs both clamps to act.
  ASSERT_GT(std::abs(aux[0] - r.u[0][0]), du[0]);
  ASSERT_TRUE(aux[0] > 0.6 || aux[0] < 0.0) << aux.transpose();
  const Eigen::VectorXd lo = (r.u[0] - du).cwiseMax(d.sets.input_limits.lower);
  const Eigen::VectorXd hi = (r.u[0] + du).cwiseMin(d.sets.input_limits.upper);
  EXPECT_TRUE(matricesNear(u, aux.cwiseMax(lo).cwiseMin(hi), kLawTol)) << u.transpose() << " aux " << aux.transpose();
  EXPECT_LE((u - r.u[0]).cwiseAbs()[0], du[0] + kLawTol);
  EXPECT_LE((u - r.u[0]).cwiseAbs()[1], du[1] + kLawTol);
  EXPECT_TRUE(res.input_error_clamped);
  EXPECT_TRUE(res.saturated) << "the command left U: counted as an input violation (decision 38)";
  std::printf("fallback: u_ref - K dx = (%.4f, %.4f), applied (%.4f, %.4f), u_ref (%.4f, %.4f)\n", aux[0], aux[1], u[0],
              u[1], r.u[0][0], r.u[0][1]);
  // Back to the QP inside the constraints: no fallback flag.
  const auto ok = mpc.step(1, r.x[1] + smallError(), u);
  EXPECT_TRUE(ok.status == StepStatus::kOptimal || ok.status == StepStatus::kSuboptimal);
  EXPECT_FALSE(ok.input_error_clamped);
}

TEST(TubeMpc, FallbackWithoutTubeSetsSaturatesToUOnly) {
  // A design without sets: ΔU is not assumed by anything; a stale input_error is ignored.
  core::DesignArtifact d = lqrArtifact(1, false);
  d.sets.input_error = core::Box::symmetric(Eigen::VectorXd::Constant(2, 1e-3));
  runtime::TubeMpcOptions o;
  o.input_limits = core::Box((Eigen::VectorXd(2) << 0.0, -3.0).finished(), (Eigen::VectorXd(2) << 0.6, 3.0).finished());
  o.state_error_bound = stateErrorBound();
  TubeMpc mpc(Scheduler(d, hoverReference(20)), o);
  Eigen::VectorXd u(2);
  const Eigen::VectorXd x = farState();
  const runtime::StepResult res = mpc.step(0, x, u);
  ASSERT_EQ(res.status, StepStatus::kFallback) << runtime::toString(res.qp_status);
  const Eigen::VectorXd aux = hoverInput() - d.nodes[0].K * x;
  EXPECT_TRUE(matricesNear(u, aux.cwiseMax(o.input_limits.lower).cwiseMin(o.input_limits.upper), kLawTol));
  EXPECT_FALSE(res.input_error_clamped);
  EXPECT_TRUE(res.saturated);
}

TEST(TubeMpc, RefusesANonFiniteCommand) {
  // Issue 16: K rows of ±1e308 made u_ref − K Δx NaN, and saturation let the NaN through.
  core::DesignArtifact d = lqrArtifact(1);
  d.nodes[0].K(0, 1) = 1e308;
  d.nodes[0].K(0, 3) = -1e308;
  TubeMpc mpc(Scheduler(d, hoverReference(20)));
  Eigen::VectorXd u(2);
  Eigen::VectorXd x = farState();
  x[3] = 2.0;  // K Δx = 2e308 − 2e308: inf − inf = NaN
  const runtime::StepResult res = mpc.step(0, x, u);
  ASSERT_EQ(res.status, StepStatus::kFallback) << runtime::toString(res.qp_status);
  EXPECT_TRUE(res.command_refused);
  ASSERT_TRUE(u.allFinite()) << u.transpose();
  const Eigen::VectorXd sat = hoverInput().cwiseMax(d.sets.input_limits.lower).cwiseMin(d.sets.input_limits.upper);
  EXPECT_TRUE(matricesNear(u, sat, 0.0));
  // A finite fallback is not flagged.
  TubeMpc ok(Scheduler(lqrArtifact(1), hoverReference(20)));
  EXPECT_FALSE(ok.step(0, farState(), u).command_refused);
}

TEST(TubeMpc, RefusesAnInputErrorBoxWithoutZero) {
  core::DesignArtifact d = lqrArtifact(1);
  d.sets.input_error = core::Box((Eigen::VectorXd(2) << 0.01, -0.6).finished(), (Eigen::VectorXd(2) << 0.05, 0.6).finished());
  EXPECT_THROW(TubeMpc(Scheduler(d, hoverReference(5))), InputError);
}

TEST(TubeMpc, WithoutSetsUsesTheUntightenedOptionBoxes) {
  const core::DesignArtifact d = lqrArtifact(1, false);
  runtime::TubeMpcOptions o;
  Eigen::VectorXd lo(2), hi(2);
  lo << 0.0, -3.0;
  hi << 0.6, 3.0;
  o.input_limits = core::Box(lo, hi);
  o.state_error_bound = stateErrorBound();
  TubeMpc mpc(Scheduler(d, hoverReference(20)), o);
  EXPECT_TRUE(mpc.untightened());
  ASSERT_TRUE(mpc.buildQp(0, smallError()));
  EXPECT_EQ(mpc.qp().start, runtime::StartKind::kFixed);
  EXPECT_TRUE(matricesNear(mpc.qp().xhi[0], stateErrorBound(), 0.0));
  EXPECT_TRUE(matricesNear(mpc.qp().uhi[0], hi - hoverInput(), kTightTol));
  o.state_error_bound = Eigen::VectorXd::Ones(5);
  EXPECT_THROW(TubeMpc(Scheduler(d, hoverReference(20)), o), InputError);
}

TEST(TubeMpc, RefusesNonBoxStateConstraints) {
  core::DesignArtifact d = lqrArtifact(1);
  d.sets.tightened_state.H.row(0) << 1, 1, 0, 0, 0, 0;
  EXPECT_THROW(TubeMpc(Scheduler(d, hoverReference(5))), InputError);
}

}  // namespace
}  // namespace tubewalk::test
