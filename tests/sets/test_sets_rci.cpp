// The gain-independent robust-control-invariance bound (rci_bound.hpp, decision 148): exact
// answers of scalar systems (both sides of the threshold), the vertex-unaware semantics, the
// propagation along a graph edge, and a real certified tube inside the bound.
#include <gtest/gtest.h>

#include "drone_tube_support.hpp"
#include "tubewalk/design/rci_bound.hpp"

using namespace tubewalk;
using design::RciBoundStatus;
using design::RciNodeInput;

namespace {

RciNodeInput scalarNode(int id, std::vector<std::pair<double, double>> ab, double w, double u,
                        std::vector<int> successors) {
  RciNodeInput nd;
  nd.id = id;
  for (const auto& [a, b] : ab) nd.vertices.push_back({Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b)});
  nd.disturbance = core::Box::symmetric(Eigen::VectorXd::Constant(1, w));
  nd.input = core::Box::symmetric(Eigen::VectorXd::Constant(1, u));
  nd.successors = std::move(successors);
  return nd;
}

const core::Box kX = core::Box::symmetric(Eigen::VectorXd::Constant(1, 2.0));

}  // namespace

// x⁺ = a x + b u + w, |u| ≤ 1, |w| ≤ w̄, |x| ≤ 2: [−s, s] is robustly control invariant iff
// w̄ ≤ s and (a − 1) s ≤ |b| − w̄, so one exists iff a w̄ ≤ |b|; the largest is s = (|b| − w̄)/(a − 1)
// (capped at 2). a = 1.2: w̄ = 0.8 gives s = 1; w̄ = 0.9 gives none.
TEST(RciBound, ScalarUnstableSystemHasTheExactLargestInvariantInterval) {
  const auto r = design::robustControlInvariantBound({scalarNode(0, {{1.2, 1.0}}, 0.8, 1.0, {0})}, kX);
  ASSERT_EQ(r.status, RciBoundStatus::kConverged) << r.summary();
  ASSERT_EQ(r.boxes.size(), 1u);
  EXPECT_GE(r.boxes[0].upper[0], 1.0);  // outer: never below the true set
  EXPECT_LE(r.boxes[0].upper[0], 1.0 + 1e-7);
  EXPECT_LE(r.boxes[0].lower[0], -1.0);
  EXPECT_GE(r.boxes[0].lower[0], -1.0 - 1e-7);
}

TEST(RciBound, ScalarUnstableSystemBeyondTheThresholdIsProvedEmpty) {
  const auto r = design::robustControlInvariantBound({scalarNode(3, {{1.2, 1.0}}, 0.9, 1.0, {3})}, kX);
  ASSERT_EQ(r.status, RciBoundStatus::kEmpty) << r.summary();
  EXPECT_EQ(r.empty_node, 3);
  EXPECT_NE(r.summary().find("EMPTY at node 3"), std::string::npos) << r.summary();
  // Just inside the threshold (a w̄ = 0.996 ≤ 1): not empty.
  const auto in = design::robustControlInvariantBound({scalarNode(3, {{1.2, 1.0}}, 0.83, 1.0, {3})}, kX, {20000, 1e-12});
  EXPECT_NE(in.status, RciBoundStatus::kEmpty) << in.summary();
}

// The feedback does not know the vertex: with b ∈ {−1, +1} no input helps, so an unstable a has
// no invariant interval (with a known vertex, u = −a x / b would hold [−w̄, w̄]) and a stable a keeps
// the whole ΔX (u = 0 works there: s = 2 ≥ w̄ / (1 − a)).
TEST(RciBound, FeedbackCannotUseTheVertex) {
  const auto unstable = design::robustControlInvariantBound({scalarNode(0, {{1.1, 1.0}, {1.1, -1.0}}, 0.01, 1.0, {0})}, kX);
  EXPECT_EQ(unstable.status, RciBoundStatus::kEmpty) << unstable.summary();
  const auto known = design::robustControlInvariantBound({scalarNode(0, {{1.1, 1.0}}, 0.01, 1.0, {0})}, kX);
  EXPECT_NE(known.status, RciBoundStatus::kEmpty) << known.summary();
  const auto stable = design::robustControlInvariantBound({scalarNode(0, {{0.9, 1.0}, {0.9, -1.0}}, 0.01, 1.0, {0})}, kX);
  ASSERT_EQ(stable.status, RciBoundStatus::kConverged) << stable.summary();
  EXPECT_DOUBLE_EQ(stable.boxes[0].upper[0], 2.0);
}

// Node 1 is fine alone (a = 0.5) but its only successor, node 2, admits no invariant interval:
// the proof reaches node 2 first and the edge 1 → 2 cannot be used either; without the edge
// node 1 keeps a non-empty box.
TEST(RciBound, EmptinessIsReportedAtTheNodeThatCausesIt) {
  const auto r = design::robustControlInvariantBound(
      {scalarNode(1, {{0.5, 1.0}}, 0.1, 1.0, {2}), scalarNode(2, {{1.2, 1.0}}, 0.9, 1.0, {2})}, kX);
  ASSERT_EQ(r.status, RciBoundStatus::kEmpty) << r.summary();
  EXPECT_EQ(r.empty_node, 2);
  const auto alone = design::robustControlInvariantBound({scalarNode(1, {{0.5, 1.0}}, 0.1, 1.0, {1})}, kX);
  EXPECT_EQ(alone.status, RciBoundStatus::kConverged) << alone.summary();
}

// A certified tube is robustly control invariant with u = −K e, so it lies inside the bound's
// boxes, which therefore are not empty (the one-node tube problem of the paper's mission).
TEST(RciBound, CertifiedDroneTubeLiesInsideTheBound) {
  const auto c = test::designDroneTube("crazyflie_forward_tube.yaml");
  ASSERT_EQ(c.sets.status, design::TubeSetStatus::kCertified) << c.sets.message;
  const auto r = design::rciBoundOfTubeSets(c.in, c.dr.ldi, c.sets, {400, 1e-9});
  ASSERT_NE(r.status, RciBoundStatus::kEmpty) << r.summary();
  ASSERT_NE(r.status, RciBoundStatus::kNotRun);
  ASSERT_EQ(r.boxes.size(), c.in.nodes.size());
  const core::Box& z = c.sets.rpi_box;
  for (const core::Box& b : r.boxes)
    for (Eigen::Index j = 0; j < z.dim(); ++j) {
      EXPECT_LE(b.lower[j], z.lower[j] + 1e-9) << "state " << j;
      EXPECT_GE(b.upper[j], z.upper[j] - 1e-9) << "state " << j;
    }
}
