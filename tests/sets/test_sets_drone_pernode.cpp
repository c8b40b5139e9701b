// Per-node tubes on the drone (decision 131): the three-node forward problem with the rate bound
// lowered to 2 rad/s (tests/sets/data/forward_3nodes_path.yaml: nodes {63, 0, 1} of a 64-cell pitch
// ring, the path 63 ↔ 0 ↔ 1 with self-loops and no 63 ↔ 1 edge) and sets.tube: per_node. Every
// edge (i, j) is re-checked by independent LPs (Φ_{i,v} Z_i ⊕ W_i ⊆ Z_j) and by a Monte-Carlo of
// true RK4-plant steps: random references in node i's cell, nominal states in ΔX₋,i, nominal
// inputs in ΔU₋,i, tube errors in Z_i, disturbances in D; the true error minus the QP's linear
// prediction must land in Z_j for every successor j. One test: the design runs once.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "drone_tube_support.hpp"
#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/jacobian_correction.hpp"

using namespace tubewalk;

using test::PolytopeSampler;
using test::drawErrorStep;
using test::ErrorStep;
using test::violation;

TEST(SetsDronePerNode, PathGraphPerNodeTubesHoldOnEveryEdgeForTheRk4Plant) {
  const test::DroneTubeCase c =
      test::designDroneTube(std::string(TUBEWALK_SOURCE_DIR) + "/tests/sets/data/forward_3nodes_path.yaml");
  const graph::Problem& prob = c.prob;
  ASSERT_EQ(prob.sets.tube, "per_node");
  ASSERT_TRUE(c.dr.certified());
  const design::TubeSetInput& in = c.in;
  const design::TubeSetResult& sets = c.sets;
  const std::string summary = design::summarizeTubeSets(sets, c.dr.artifact.state_names);
  std::cout << summary;
  ASSERT_EQ(sets.status, design::TubeSetStatus::kCertified) << summary;
  ASSERT_EQ(sets.sets.tube, "per_node");
  const std::size_t N = in.nodes.size();
  ASSERT_EQ(N, 3u);
  auto indexOf = [&](int id) {
    for (std::size_t q = 0; q < N; ++q)
      if (in.nodes[q].ldi.id == id) return q;
    ADD_FAILURE() << "no node " << id;
    return std::size_t{0};
  };
  // The path: the side nodes do not reach each other.
  for (const design::TubeNodeInput& nd : in.nodes) {
    if (nd.ldi.id != 0) {
      EXPECT_EQ(nd.successors.size(), 2u) << "node " << nd.ldi.id;
    }
  }
  design::GlpkLpSolver lp;

  // 1. Every edge by independent LPs, on the stored sets.
  double worst_lp = -1e300;
  for (std::size_t i = 0; i < N; ++i) {
    const core::HPolytope& Zi = sets.nodes[i].tube;
    ASSERT_EQ(Zi.rows(), sets.sets.rpi.rows());
    for (int jid : in.nodes[i].successors) {
      const core::HPolytope& Zj = sets.nodes[indexOf(jid)].tube;
      for (const MatrixXd& Phi : design::closedLoops(in.nodes[i].ldi, in.nodes[i].K))
        for (Index r = 0; r < Zj.rows(); ++r) {
          const VectorXd t = Zj.H.row(r).transpose();
          const core::LpResult s = Zi.support(Phi.transpose() * t, lp);
          ASSERT_TRUE(s.optimal());
          worst_lp = std::max(worst_lp, s.value + sets.nodes[i].effective.support(t) - Zj.h[r]);
        }
    }
  }
  std::cout << "per-node tubes: worst LP edge violation " << worst_lp << "\n";
  EXPECT_LE(worst_lp, 0.0);

  // 2. Monte-Carlo of the true RK4 plant along every edge.
  const core::DiscreteModel& map = *c.map;
  const core::DiscreteModel& plant = *c.plant;
  const core::Box& D = in.disturbance;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto in_ = [&](double lo, double hi) { return lo + uni(rng) * (hi - lo); };
  std::vector<PolytopeSampler> zs;
  for (std::size_t i = 0; i < N; ++i) zs.emplace_back(sets.nodes[i].tube, 120, 5 + static_cast<unsigned>(i));
  double worst = -1e300;
  int outside = 0;
  const int samples = 9000;
  for (int s = 0; s < samples; ++s) {
    const std::size_t i = static_cast<std::size_t>(s % 3);
    const design::TubeNodeInput& nd = in.nodes[i];
    const core::Box cell = prob.graph.node(nd.ldi.id).cell;
    const core::Box R = design::referenceRegion(nd.region, in.state_error);
    const core::HPolytope& Xt = sets.nodes[i].tightened_state;
    const core::Box Xtb(-Xt.h.tail(6), Xt.h.head(6));
    const core::Box Ut(in.input_error.lower + sets.nodes[i].input_tightening.head(2),
                       in.input_error.upper - sets.nodes[i].input_tightening.tail(2));
    const VectorXd uc = c.dr.artifact.nodes[i].u_center;
    // The QP's prediction at the reference, with the node's correction (decision 106).
    const ErrorStep st = drawErrorStep(in_, cell, R, uc, Xtb, Ut, D, map, nd.ldi.correction);
    const VectorXd &xr = st.xr, &ur = st.ur, &xb = st.xb, &ub = st.ub, &d = st.d;
    const MatrixXd &A = st.A, &B = st.B;
    const VectorXd e = zs[i].draw();
    VectorXd dx = plant.step(xr + xb + e, ur + ub - nd.K * e) + d - plant.step(xr, ur);
    dx[2] = core::wrapAngle(dx[2]);
    const VectorXd dev = dx - (A * xb + B * ub);
    for (int jid : nd.successors) {
      const double v = violation(sets.nodes[indexOf(jid)].tube, dev);
      worst = std::max(worst, v);
      if (v > 1e-12) ++outside;
    }
  }
  std::cout << "per-node tubes: worst normalised violation of " << samples << " RK4-plant steps (every successor) "
            << worst << "\n";
  EXPECT_EQ(outside, 0) << "worst violation " << worst;
  EXPECT_TRUE(sets.proof.rpi.holds);
  EXPECT_TRUE(sets.proof.terminal.invariance.holds);
}
