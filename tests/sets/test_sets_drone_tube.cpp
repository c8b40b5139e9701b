// The forward tube problem (examples/problems/crazyflie_forward_tube.yaml): the tube sets are
// certified by LP, and Monte-Carlo samples of the nonlinear maps confirm them: X_f under the
// auxiliary law on the nonlinear design map (nominal case), Z_x for the true error under the RK4
// plant with random references, nominal states and inputs, tube errors and disturbances in D.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <random>

#include "drone_tube_support.hpp"
#include "tubewalk/core/jacobian_correction.hpp"
#include "tubewalk/core/angles.hpp"

using namespace tubewalk;

namespace {

using TubeFixture = test::DroneTubeCase;
using test::PolytopeSampler;
using test::violation;

const TubeFixture& fixture() {
  static const TubeFixture f = test::designDroneTube("crazyflie_forward_tube.yaml");
  return f;
}

}  // namespace

TEST(SetsDroneTube, EverySetIsCertifiedByLp) {
  const TubeFixture& f = fixture();
  const std::string summary = design::summarizeTubeSets(f.sets, f.dr.artifact.state_names);
  ASSERT_TRUE(f.dr.certified());
  ASSERT_EQ(f.sets.status, design::TubeSetStatus::kCertified) << summary;
  EXPECT_TRUE(f.sets.rpi_certified);
  // Independent LP check of F(Z) ⊆ Z at every vertex with every node's W.
  design::GlpkLpSolver lp;
  const core::HPolytope& Z = f.sets.sets.rpi;
  std::vector<std::vector<MatrixXd>> loops;
  std::vector<VectorXd> wz;
  for (std::size_t i = 0; i < f.in.nodes.size(); ++i) {
    loops.push_back(design::closedLoops(f.in.nodes[i].ldi, f.in.nodes[i].K));
    VectorXd w(Z.rows());
    for (Index j = 0; j < Z.rows(); ++j) w[j] = f.sets.nodes[i].effective.support(Z.H.row(j).transpose());
    wz.push_back(w);
  }
  EXPECT_LE(design::rpiViolation(Z, loops, wz, lp), 0.0) << summary;
  // Bounded, inside ΔX, tightened sets contain 0.
  const core::Box bb = Z.boundingBox(lp);
  for (Index j = 0; j < 6; ++j) {
    EXPECT_LT(bb.upper[j], f.in.state_error.upper[j]) << "state " << j;
    EXPECT_GT(bb.lower[j], f.in.state_error.lower[j]) << "state " << j;
  }
  EXPECT_TRUE(f.sets.sets.tightened_state.contains(VectorXd::Zero(6)));
  for (const design::NodeTubeReport& n : f.sets.nodes) {
    EXPECT_TRUE(n.terminal_invariant && n.terminal_admissible && n.terminal_nonempty && n.terminal_bounded) << summary;
    EXPECT_TRUE(n.input_set.contains(VectorXd::Zero(2))) << summary;
  }
  EXPECT_NE(summary.find("RPI proved"), std::string::npos) << summary;
  EXPECT_TRUE(f.sets.proof.rpi.holds && f.sets.proof.rpi.worst_slack >= f.sets.proof.slack_required) << summary;
}

TEST(SetsDroneTube, TerminalSetHoldsForTheNonlinearMapUnderTheAuxiliaryLaw) {
  const TubeFixture& f = fixture();
  ASSERT_EQ(f.sets.status, design::TubeSetStatus::kCertified);
  const design::NodeTubeReport& node = f.sets.nodes.front();
  const core::HPolytope& Xf = node.terminal_set;
  const MatrixXd& K = f.in.nodes.front().K;
  PolytopeSampler sampler(Xf, 80, 11);
  ASSERT_GT(sampler.size(), 12u);
  // Nominal case: the hover reference of node 0 (a fixed point of the design map and of the
  // plant). With a plant correction the polytope describes the plant, so the plant steps.
  const VectorXd xr = VectorXd::Zero(6);
  const VectorXd ur = f.dr.artifact.nodes.front().u_center;
  const core::DiscreteModel& map = f.in.nodes.front().ldi.correction.size() > 0 ? *f.plant : *f.map;
  ASSERT_LT((map.step(xr, ur) - xr).norm(), 1e-12);
  double worst = -1e300;
  for (int s = 0; s < 10000; ++s) {
    const VectorXd e = sampler.draw();
    const VectorXd u = ur - K * e;
    const VectorXd ep = map.step(xr + e, u) - xr;
    worst = std::max(worst, violation(Xf, ep));
  }
  // Inside up to the second-order terms of the nonlinear map (0.1 mm / 0.1 mrad).
  std::cout << "X_f: worst normalised violation of 10000 nonlinear steps " << worst << "\n";
  EXPECT_LE(worst, 1e-4);
}

TEST(SetsDroneTube, TrueErrorUnderTheRk4PlantStaysInTheTube) {
  const TubeFixture& f = fixture();
  ASSERT_EQ(f.sets.status, design::TubeSetStatus::kCertified);
  const core::HPolytope& Z = f.sets.sets.rpi;
  const MatrixXd& K = f.in.nodes.front().K;
  const core::Box& D = f.in.disturbance;
  const core::Box cell = f.prob.graph.node(0).cell;
  // Nominal states in ΔX₋ and nominal inputs in ΔU₋ (relative part, around the reference).
  const core::HPolytope& Xt = f.sets.sets.tightened_state;
  const core::Box Xtb(-Xt.h.tail(6), Xt.h.head(6));
  const core::Box Ut(f.sets.sets.input_error.lower + f.sets.nodes.front().input_tightening.head(2),
                     f.sets.sets.input_error.upper - f.sets.nodes.front().input_tightening.tail(2));
  PolytopeSampler sampler(Z, 120, 5);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + uni(rng) * (hi - lo); };
  const VectorXd uc = f.dr.artifact.nodes.front().u_center;
  double worst = -1e300;
  int outside = 0;
  for (int s = 0; s < 10000; ++s) {
    VectorXd xr = VectorXd::Zero(6), ur(2), xb(6), ub(2), d(6);
    xr[0] = in(-1, 1);
    xr[1] = in(-0.5, 0.5);
    xr[2] = in(cell.lower[0], cell.upper[0]);
    xr[3] = in(-0.1, 0.1);
    xr[4] = in(-0.1, 0.1);
    xr[5] = in(-0.2, 0.2);
    ur << uc[0] + in(-0.02, 0.02), in(-0.3, 0.3);
    for (Index i = 0; i < 6; ++i) xb[i] = in(Xtb.lower[i], Xtb.upper[i]);
    for (Index i = 0; i < 2; ++i) ub[i] = in(Ut.lower[i], Ut.upper[i]);
    for (Index i = 0; i < 6; ++i) d[i] = in(D.lower[i], D.upper[i]);
    const VectorXd e = sampler.draw();
    MatrixXd A, B;
    f.map->jacobians(xr, ur, A, B);
    const MatrixXd& C = f.in.nodes.front().ldi.correction;  // the QP's prediction (decision 106)
    if (C.size() > 0) core::applyJacobianCorrection(*f.map->continuous().affineJacobian(), C, xr, ur, A, B);
    const VectorXd xr_next = f.plant->step(xr, ur);
    const VectorXd x_next = f.plant->step(xr + xb + e, ur + ub - K * e) + d;
    VectorXd dx = x_next - xr_next;
    dx[2] = core::wrapAngle(dx[2]);
    const VectorXd ep = dx - (A * xb + B * ub);
    const double v = violation(Z, ep);
    worst = std::max(worst, v);
    if (v > 1e-12) ++outside;
  }
  std::cout << "Z_x: worst normalised violation of 10000 RK4-plant steps " << worst << "\n";
  EXPECT_EQ(outside, 0) << "worst violation " << worst;
}

// Issue 12: X_f must be invariant for the whole model family the QP can see (the Jacobian at
// any reference point of the node lies in its polytope), not only for the nominal loop. The
// default design is checked under random vertex-loop mixtures and under true Jacobians at random
// reference points; the nominal-only variant (sets.terminal_all_vertices: false) fails the same
// check, which is what makes the check able to fail.
TEST(SetsDroneTube, TerminalSetIsInvariantForTheWholeModelFamily) {
  const TubeFixture& f = fixture();
  ASSERT_EQ(f.sets.status, design::TubeSetStatus::kCertified) << f.sets.message;
  EXPECT_TRUE(f.sets.proof.terminal_all_vertices);
  EXPECT_TRUE(f.sets.proof.terminal.invariance.holds) << f.sets.proof.terminal.invariance.worst_slack;
  const int samples = test::terminalSamples(200);
  const auto sets = test::terminalSets(f.sets);
  if (std::getenv("TUBEWALK_XF_REFERENCE_ONLY") != nullptr) {  // the long measurement of the closing note
    const double ref = test::worstTerminalSlack(f, sets, samples, 6, false);
    std::cout << "X_f(0): worst relative slack over " << samples << " reference-point Jacobians " << ref << "\n";
    EXPECT_GE(ref, 0.0);
    return;
  }
  const double mix = test::worstTerminalSlack(f, sets, samples, 5, true);
  const double ref = test::worstTerminalSlack(f, sets, samples, 6, false);
  std::cout << "X_f(0) " << sets[0].rows() << " rows (" << f.sets.proof.terminal_method << "): worst relative slack over "
            << samples << " vertex mixtures " << mix << ", over " << samples << " reference-point Jacobians " << ref << "\n";
  EXPECT_GE(mix, 0.0);
  EXPECT_GE(ref, 0.0);

  // The nominal-only set of decision 33 is refused by the same sampling.
  design::GlpkLpSolver lp;
  graph::SetOptions nominal = f.prob.sets;
  nominal.terminal_all_vertices = false;
  // The problem file declares sets.terminal: scaled_tube (decision 165); alpha Z_x is invariant
  // for every vertex loop whatever terminal_all_vertices says, so the nominal-only set of
  // decision 33 is the maximal admissible set of the nominal loop (it converges there).
  nominal.terminal = "maximal";
  const design::TubeSetResult old = design::computeTubeSets(f.in, nominal, lp);
  ASSERT_FALSE(old.proof.terminal_all_vertices);
  const auto old_sets = test::terminalSets(old);
  ASSERT_FALSE(old_sets.empty());
  ASSERT_GT(old_sets[0].rows(), 0);
  const double old_mix = test::worstTerminalSlack(f, old_sets, samples, 5, true);
  const double old_ref = test::worstTerminalSlack(f, old_sets, samples, 6, false);
  std::cout << "nominal-only X_f(0) " << old_sets[0].rows() << " rows: worst slack mixtures " << old_mix
            << ", reference-point Jacobians " << old_ref << "\n";
  EXPECT_LT(old_mix, 0.0);
  EXPECT_LT(old_ref, 0.0);
}
