// Per-node tubes (sets.tube: per_node, decision 131) on a path graph 7 ↔ 0 ↔ 1 (self-loops, no
// edge 7 ↔ 1) of linear nodes whose W differ: node 1's Jacobian polytope is wide (large W_mm),
// nodes 7 and 0 are exact. Per-node tubes must then be strictly smaller than the common tube at
// the far side (7), the family must satisfy Φ_{i,v} Z_i ⊕ W_i ⊆ Z_j on every edge (an independent
// LP re-check and a Monte-Carlo of random walks), and a shrunk family must fail that re-check.
#include <gtest/gtest.h>

#include <random>

#include "sets_test_util.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

using namespace tubewalk;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

design::TubeSetInput pathGraph() {
  design::TubeSetInput in;
  MatrixXd A(2, 2), B(2, 1);
  A << 1.0, 0.1, 0.0, 1.0;
  B << 0.005, 0.1;
  const MatrixXd Q = Eigen::Vector2d(10, 1).asDiagonal().toDenseMatrix();
  const MatrixXd R = 0.1 * MatrixXd::Identity(1, 1);
  const std::vector<int> ids = {7, 0, 1};
  const std::vector<std::vector<int>> succ = {{7, 0}, {7, 0, 1}, {0, 1}};
  for (std::size_t k = 0; k < ids.size(); ++k) {
    design::TubeNodeInput nd;
    nd.ldi.id = ids[k];
    nd.ldi.A_nominal = A;
    nd.ldi.B_nominal = B;
    if (ids[k] == 1) {  // uncertain damping: A(1, 1) ∈ [0.97, 1.03]
      for (double d : {-0.03, 0.03}) {
        MatrixXd Av = A;
        Av(1, 1) += d;
        nd.ldi.vertices.push_back({Av, B});
      }
    } else {
      nd.ldi.vertices.push_back({A, B});
    }
    nd.K = test::dlqr(A, B, Q, R, &nd.P);
    nd.successors = succ[k];
    nd.u_ref_range = core::Box(VectorXd::Zero(1), VectorXd::Zero(1));
    in.nodes.push_back(nd);
  }
  in.state_error = core::Box::symmetric(Eigen::Vector2d(1.0, 1.0));
  in.input_error = core::Box::symmetric(VectorXd::Constant(1, 20.0));
  in.input_limits = core::Box::symmetric(VectorXd::Constant(1, 20.0));
  in.disturbance = core::Box::symmetric(Eigen::Vector2d(0.001, 0.002));
  return in;
}

/// Independent LP re-check: max over edges (i, j), vertices v, rows r of Z_j of
/// h_{Z_i}(Φ_{i,v}ᵀ t_r) + h_{W_i}(t_r) − c_{j,r} (one LP per support value).
double edgeViolation(const design::TubeSetInput& in, const std::vector<core::HPolytope>& Z,
                     const std::vector<core::Box>& W, core::LpSolver& lp) {
  double worst = -1e300;
  for (std::size_t i = 0; i < in.nodes.size(); ++i)
    for (int jid : in.nodes[i].successors)
      for (std::size_t j = 0; j < in.nodes.size(); ++j) {
        if (in.nodes[j].ldi.id != jid) continue;
        for (const auto& v : in.nodes[i].ldi.vertices) {
          const MatrixXd Phi = v.A - v.B * in.nodes[i].K;
          for (Index r = 0; r < Z[j].rows(); ++r) {
            const VectorXd t = Z[j].H.row(r).transpose();
            const core::LpResult s = Z[i].support(Phi.transpose() * t, lp);
            EXPECT_TRUE(s.optimal());
            worst = std::max(worst, s.value + W[i].support(t) - Z[j].h[r]);
          }
        }
      }
  return worst;
}

}  // namespace

TEST(SetsPerNode, PathGraphTubesDifferFromCommonAndHoldOnEveryEdge) {
  design::GlpkLpSolver lp;
  const design::TubeSetInput in = pathGraph();
  graph::SetOptions common, per;
  per.tube = "per_node";
  const design::TubeSetResult rc = design::computeTubeSets(in, common, lp);
  const design::TubeSetResult rp = design::computeTubeSets(in, per, lp);
  const std::string sc = design::summarizeTubeSets(rc, {"p", "v"}), sp = design::summarizeTubeSets(rp, {"p", "v"});
  ASSERT_EQ(rc.status, design::TubeSetStatus::kCertified) << sc;
  ASSERT_EQ(rp.status, design::TubeSetStatus::kCertified) << sp;
  EXPECT_EQ(rc.sets.tube, "common");
  EXPECT_EQ(rp.sets.tube, "per_node");
  EXPECT_TRUE(rp.proof.rpi.holds) << sp;
  ASSERT_EQ(rp.nodes.size(), 3u);
  std::vector<core::HPolytope> Z;
  std::vector<core::Box> W;
  for (const design::NodeTubeReport& n : rp.nodes) {
    ASSERT_EQ(n.tube.rows(), rp.sets.rpi.rows());
    EXPECT_EQ((n.tube.H - rp.sets.rpi.H).lpNorm<Eigen::Infinity>(), 0.0) << "one H for every node";
    EXPECT_TRUE(n.terminal_invariant && n.terminal_admissible) << sp;
    Z.push_back(n.tube);
    W.push_back(n.effective);
  }
  std::cout << sp;
  // 1. Every edge, by independent LPs.
  EXPECT_LE(edgeViolation(in, Z, W, lp), 0.0);
  // A family 10 % smaller at the far side must fail the same check (the check can fail).
  {
    std::vector<core::HPolytope> bad = Z;
    bad[0].h *= 0.9;
    EXPECT_GT(edgeViolation(in, bad, W, lp), 0.0);
  }
  // 2. Per-node differs from common: node 1's model error is in v only, so the side 7 (reached
  // from 7 and 0 only) is strictly smaller than the common tube and than node 1's tube in v, and
  // its tightened v box wider; in p all tubes agree to the inflation.
  const core::Box& b7 = rp.nodes[0].tube_box;
  const core::Box& b1 = rp.nodes[2].tube_box;
  const core::Box bc = rc.rpi_box;
  EXPECT_LT(b7.upper[1], 0.8 * bc.upper[1]) << sc << sp;
  EXPECT_LT(b7.upper[1], 0.8 * b1.upper[1]);
  EXPECT_LT(b7.upper[1], 0.8 * rp.nodes[1].tube_box.upper[1]) << "side 7 strictly inside the centre's tube";
  EXPECT_GT(rp.nodes[0].tightened_state.h[1], rc.sets.tightened_state.h[1] + 0.05);
  EXPECT_LE(b7.upper[0], 1.02 * bc.upper[0]);
  // 3. Monte-Carlo: random walks of the graph, random vertex mixtures and disturbances in W_i (box
  // corners half the time), errors start in Z_{σ(0)} and must stay in Z_{σ(k)}.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int outside = 0;
  for (int walk = 0; walk < 200; ++walk) {
    std::size_t i = static_cast<std::size_t>(walk % 3);
    VectorXd e = test::samplePolytope(Z[i], rp.nodes[i].tube_box, rng);
    for (int k = 0; k < 200; ++k) {
      const design::TubeNodeInput& nd = in.nodes[i];
      const double a = uni(rng);
      MatrixXd Phi = a * (nd.ldi.vertices.front().A - nd.ldi.vertices.front().B * nd.K) +
                     (1 - a) * (nd.ldi.vertices.back().A - nd.ldi.vertices.back().B * nd.K);
      VectorXd w(2);
      for (Index q = 0; q < 2; ++q)
        w[q] = uni(rng) < 0.5 ? (uni(rng) < 0.5 ? W[i].lower[q] : W[i].upper[q])
                              : W[i].lower[q] + uni(rng) * (W[i].upper[q] - W[i].lower[q]);
      const std::vector<int>& s = nd.successors;
      const int next = s[static_cast<std::size_t>(uni(rng) * static_cast<double>(s.size())) % s.size()];
      for (std::size_t q = 0; q < 3; ++q)
        if (in.nodes[q].ldi.id == next) i = q;
      e = Phi * e + w;
      if (!Z[i].contains(e, 1e-12)) ++outside;
    }
  }
  EXPECT_EQ(outside, 0);
}

TEST(SetsPerNode, CompleteGraphPerNodeEqualsCommon) {
  // All nodes reach all nodes: the per-node fixed point is the common one.
  design::GlpkLpSolver lp;
  design::TubeSetInput in = pathGraph();
  for (auto& nd : in.nodes) nd.successors = {7, 0, 1};
  graph::SetOptions common, per;
  per.tube = "per_node";
  const design::TubeSetResult rc = design::computeTubeSets(in, common, lp);
  const design::TubeSetResult rp = design::computeTubeSets(in, per, lp);
  ASSERT_EQ(rp.status, design::TubeSetStatus::kCertified) << rp.message;
  ASSERT_EQ(rc.status, design::TubeSetStatus::kCertified) << rc.message;
  for (const design::NodeTubeReport& n : rp.nodes)
    for (Index k = 0; k < 2; ++k)
      EXPECT_NEAR(n.tube_box.upper[k], rc.rpi_box.upper[k], 0.06 * rc.rpi_box.upper[k]) << "node " << n.id;
}
