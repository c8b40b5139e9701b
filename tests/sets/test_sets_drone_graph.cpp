// The three-node tube problem (examples/problems/crazyflie_forward_3nodes.yaml, nodes {63, 0, 1}
// of a 64-cell pitch ring, complete graph): every set is re-checked by LP and by Monte-Carlo
// samples of the nonlinear maps: the tube Z_x for the true error under the RK4 plant with random
// references in every node's cell, and the terminal sets X_f(i) under the auxiliary law on the
// nonlinear design map for every edge i → j. One test: the set computation (~30 s) runs once.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "drone_tube_support.hpp"
#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/jacobian_correction.hpp"
#include "tubewalk/design/plant_correction.hpp"

using namespace tubewalk;

using test::PolytopeSampler;
using test::drawErrorStep;
using test::ErrorStep;
using test::violation;

TEST(SetsDroneGraph, ThreeNodeTubeSetsAreCertifiedByLpAndHoldForTheNonlinearLoop) {
  const test::DroneTubeCase c = test::designDroneTube("crazyflie_forward_3nodes.yaml");
  const graph::Problem& prob = c.prob;
  const design::DesignResult& dr = c.dr;
  ASSERT_TRUE(dr.certified());
  const design::TubeSetInput& in = c.in;
  const core::DiscreteModel& map = *c.map;
  const core::DiscreteModel& plant = *c.plant;
  design::GlpkLpSolver lp;
  const design::TubeSetResult& sets = c.sets;
  const std::string summary = design::summarizeTubeSets(sets, dr.artifact.state_names);
  ASSERT_EQ(sets.status, design::TubeSetStatus::kCertified) << summary;
  const std::size_t N = in.nodes.size();
  ASSERT_EQ(N, 3u);
  // The graph is complete: any node may follow any node (rate bound 0.12 rad per sample > cell).
  for (const design::TubeNodeInput& nd : in.nodes) ASSERT_EQ(nd.successors.size(), 3u) << "node " << nd.ldi.id;

  // 1. Z_x: independent LP check of F(Z) ⊆ Z for every vertex loop of every node with its own W.
  const core::HPolytope& Z = sets.sets.rpi;
  std::vector<std::vector<MatrixXd>> loops;
  std::vector<VectorXd> wz;
  for (std::size_t i = 0; i < N; ++i) {
    loops.push_back(design::closedLoops(in.nodes[i].ldi, in.nodes[i].K));
    VectorXd w(Z.rows());
    for (Index j = 0; j < Z.rows(); ++j) w[j] = sets.nodes[i].effective.support(Z.H.row(j).transpose());
    wz.push_back(w);
  }
  EXPECT_LE(design::rpiViolation(Z, loops, wz, lp), 0.0) << summary;
  const core::Box bz = Z.boundingBox(lp);
  for (Index j = 0; j < 6; ++j) {
    EXPECT_LT(bz.upper[j], in.state_error.upper[j]) << "state " << j;
    EXPECT_GT(bz.lower[j], in.state_error.lower[j]) << "state " << j;
  }
  const core::HPolytope& Xt = sets.sets.tightened_state;
  ASSERT_TRUE(Xt.contains(VectorXd::Zero(6)));

  // 2. X_f(i) = α_i Z row by row (so F(Z) ⊆ Z above makes every X_f(i) invariant for every vertex
  // loop: Φ α Z ⊆ α (Z ⊖ W) ⊆ α Z), one α for the complete graph, and admissible: inside ΔX₋
  // and −K_i X_f(i) inside ΔU₋,i (support functions by LP).
  const double alpha = sets.nodes.front().terminal_scale;
  ASSERT_GT(alpha, 0.0) << summary;
  for (std::size_t i = 0; i < N; ++i) {
    const design::NodeTubeReport& rep = sets.nodes[i];
    SCOPED_TRACE("node " + std::to_string(rep.id));
    EXPECT_TRUE(rep.terminal_invariant && rep.terminal_admissible && rep.terminal_nonempty && rep.terminal_bounded);
    ASSERT_EQ(rep.terminal_set.rows(), Z.rows());
    EXPECT_EQ(rep.terminal_scale, alpha);
    EXPECT_LE((rep.terminal_set.H - Z.H).lpNorm<Eigen::Infinity>(), 0.0);
    EXPECT_LE((rep.terminal_set.h - alpha * Z.h).lpNorm<Eigen::Infinity>(), 1e-15);
    const core::Box bf = rep.terminal_set.boundingBox(lp);
    for (Index j = 0; j < 6; ++j) {
      EXPECT_LE(bf.upper[j], Xt.h[j] + 1e-12) << "state " << j;
      EXPECT_GE(bf.lower[j], -Xt.h[6 + j] - 1e-12) << "state " << j;
    }
    for (Index j = 0; j < 2; ++j) {
      const VectorXd k = in.nodes[i].K.row(j).transpose();
      const core::LpResult up = rep.terminal_set.support(-k, lp);  // max of ū_j = −K_j e
      const core::LpResult lo = rep.terminal_set.support(k, lp);   // −min
      ASSERT_TRUE(up.optimal() && lo.optimal());
      EXPECT_LE(up.value, rep.input_set.upper[j] + 1e-12) << "input " << j;
      EXPECT_GE(-lo.value, rep.input_set.lower[j] - 1e-12) << "input " << j;
    }
  }

  // 3. Monte-Carlo of the nonlinear loop, every node: random references in the node's cell (the
  // reference region: |v| ≤ jacobian range − ΔX, u_ref within ΔU of hover as the mission's), nominal states in ΔX₋, nominal inputs in ΔU₋,i, tube errors in Z_x, disturbances in
  // D; the true error of the RK4 plant minus the QP's linear prediction must land in Z_x.
  // And e ∈ X_f(i) under u = u_ref − K_i e on the nonlinear design map must land in every X_f(j),
  // up to the second-order terms of the map.
  const core::Box Xtb(-Xt.h.tail(6), Xt.h.head(6));
  const core::Box& D = in.disturbance;
  PolytopeSampler zs(Z, 120, 5);
  PolytopeSampler fs(sets.nodes.front().terminal_set, 80, 11);
  ASSERT_GT(zs.size(), 12u);
  ASSERT_GT(fs.size(), 12u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto in_ = [&](double lo, double hi) { return lo + uni(rng) * (hi - lo); };
  // Reference velocities: the reference region (jacobian_ranges ⊖ ΔX) of node 0 (the same for all).
  const core::Box R = design::referenceRegion(in.nodes.front().region, in.state_error);
  double worst_tube = -1e300, worst_terminal = -1e300;
  int outside = 0;
  for (int s = 0; s < 12000; ++s) {
    const std::size_t i = static_cast<std::size_t>(s % 3);
    const design::TubeNodeInput& nd = in.nodes[i];
    const core::Box cell = prob.graph.node(nd.ldi.id).cell;
    const MatrixXd& K = nd.K;
    const VectorXd uc = dr.artifact.nodes[i].u_center;
    const core::Box Ut(in.input_error.lower + sets.nodes[i].input_tightening.head(2),
                       in.input_error.upper - sets.nodes[i].input_tightening.tail(2));
    // The QP's prediction at the reference, with the node's correction (decision 106).
    const MatrixXd& C = nd.ldi.correction;
    const ErrorStep st = drawErrorStep(in_, cell, R, uc, Xtb, Ut, D, map, C);
    const VectorXd &xr = st.xr, &ur = st.ur, &xb = st.xb, &ub = st.ub, &d = st.d;
    const MatrixXd &A = st.A, &B = st.B;
    // Tube: the true error's deviation from the nominal prediction.
    const VectorXd e = zs.draw();
    const VectorXd xr_next = plant.step(xr, ur);
    VectorXd dx = plant.step(xr + xb + e, ur + ub - K * e) + d - xr_next;
    dx[2] = core::wrapAngle(dx[2]);
    const double v = violation(Z, dx - (A * xb + B * ub));
    worst_tube = std::max(worst_tube, v);
    if (v > 1e-12) ++outside;
    // Terminal: nominal state in X_f(i) under the auxiliary law on the nonlinear map the polytope
    // describes (the plant with a plant correction, else the design map).
    const core::DiscreteModel& fmap = C.size() > 0 ? plant : map;
    const VectorXd ef = fs.draw();
    VectorXd ep = fmap.step(xr + ef, ur - K * ef) - fmap.step(xr, ur);
    ep[2] = core::wrapAngle(ep[2]);
    for (int j : nd.successors)
      for (std::size_t q = 0; q < N; ++q)
        if (in.nodes[q].ldi.id == j) worst_terminal = std::max(worst_terminal, violation(sets.nodes[q].terminal_set, ep));
  }
  std::cout << "Z_x: worst normalised violation of 12000 RK4-plant steps " << worst_tube << "\n"
            << "X_f: worst normalised violation of 12000 nonlinear steps " << worst_terminal << "\n";
  EXPECT_EQ(outside, 0) << "worst violation " << worst_tube;
  // Second-order terms of the map over X_f (a few mm wide): far below 1e-5 (0.01 mm / 0.01 mrad).
  EXPECT_LE(worst_terminal, 1e-5);

  // 4. Issue 12: the terminal family holds for the whole model family the QP sees, on every edge:
  // random vertex-loop mixtures and true Jacobians at random reference points of each cell.
  {
    const int samples = test::terminalSamples(100);
    const auto xf = test::terminalSets(sets);
    const double mix = test::worstTerminalSlack(c, xf, samples, 21, true);
    const double ref = test::worstTerminalSlack(c, xf, samples, 22, false);
    std::cout << "three-node X_f: worst relative slack over " << samples << " mixtures per node " << mix << ", over "
              << samples << " reference-point Jacobians per node " << ref << "\n";
    EXPECT_GE(mix, 0.0);
    EXPECT_GE(ref, 0.0);
    EXPECT_TRUE(sets.proof.terminal.invariance.holds);
    EXPECT_TRUE(sets.proof.rpi.holds);
  }
}
