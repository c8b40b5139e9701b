#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "tubewalk/core/error.hpp"
#include "tubewalk/graph/partition_graph.hpp"

namespace tubewalk::graph {
namespace {

constexpr double kPi = std::numbers::pi;

/// Partition of coordinate 0 with the given boundaries; nodes for `use` (all cells if empty).
struct Fixture {
  std::vector<CoordinatePartition> coords;
  std::vector<Node> nodes;
};

Fixture makePartition(std::vector<double> boundaries, bool wrap, std::vector<int> use = {}) {
  Fixture f;
  CoordinatePartition c;
  c.state = 0;
  c.wrap = wrap;
  c.boundaries = std::move(boundaries);
  for (int k = 0; k < c.cellCount(); ++k)
    c.centers.push_back(0.5 * (c.boundaries[static_cast<std::size_t>(k)] + c.boundaries[static_cast<std::size_t>(k) + 1]));
  if (use.empty())
    for (int k = 0; k < c.cellCount(); ++k) use.push_back(k);
  for (int id : use) {
    Node n;
    n.id = id;
    n.cell_index = {id};
    n.cell = core::Box(VectorXd::Constant(1, c.boundaries[static_cast<std::size_t>(id)]),
                       VectorXd::Constant(1, c.boundaries[static_cast<std::size_t>(id) + 1]));
    n.theta = VectorXd::Constant(1, c.centers[static_cast<std::size_t>(id)]);
    n.x_center = VectorXd::Zero(2);
    n.x_center[0] = n.theta[0];
    n.u_center = VectorXd::Zero(1);
    f.nodes.push_back(n);
  }
  f.coords.push_back(c);
  return f;
}

/// The paper's ring: 8 cells [iπ/4 − π/8, iπ/4 + π/8).
Fixture ring(std::vector<int> use = {}) {
  std::vector<double> b;
  for (int i = 0; i <= 8; ++i) b.push_back(-kPi / 8 + i * kPi / 4);
  return makePartition(b, true, std::move(use));
}

PartitionGraph fromRate(const Fixture& f, double rate, double ts) {
  return PartitionGraph(f.coords, f.nodes, PartitionGraph::edgesFromRateBound(f.coords, f.nodes, {rate}, ts));
}

VectorXd state(double theta) {
  VectorXd x = VectorXd::Zero(2);
  x[0] = theta;
  return x;
}

TEST(PartitionGraph, RingFromRateBoundHasNeighboursWithWrap) {
  const PartitionGraph g = fromRate(ring(), 3.0, 0.04);
  EXPECT_EQ(g.size(), 8);
  EXPECT_EQ(g.edgeCount(), 24);
  for (int i = 0; i < 8; ++i) {
    const std::vector<int> want = [&] {
      std::set<int> s{(i + 7) % 8, i, (i + 1) % 8};
      return std::vector<int>(s.begin(), s.end());
    }();
    EXPECT_EQ(g.successors(i), want) << "node " << i;
    EXPECT_EQ(g.predecessors(i), want) << "node " << i;
  }
  EXPECT_TRUE(g.hasEdge(7, 0));
  EXPECT_TRUE(g.hasEdge(0, 7));
  EXPECT_FALSE(g.hasEdge(0, 2));
  ASSERT_EQ(g.stronglyConnectedComponents().size(), 1u);
}

TEST(PartitionGraph, HugeRateBoundsConnectEveryCellWithoutLooping) {
  // Issue 16: k_max = ceil((δ + w)/2π) + 1 looped ~1e9 times for rate_bound 1.5e11 (40 s for 3
  // nodes) and overflowed int above (rate_bound 1e12 kept only the self-loops).
  for (double rate : {50.0, 1.5e11, 1e12, 1e300}) {
    const PartitionGraph g = fromRate(ring({0, 3, 5}), rate, 0.04);
    EXPECT_EQ(g.edgeCount(), 9) << "rate_bound " << rate;  // complete on 3 nodes, self-loops included
    EXPECT_TRUE(g.hasEdge(0, 5)) << rate;
  }
}

TEST(PartitionGraph, RateBoundBoundaryTouchingIsNotAnEdge) {
  // One sample moves θ by δ = r T_s. Reaching cell i+2 needs δ > π/4 (the far cell starts exactly
  // π/4 above the top of C_i; touching does not count, cells are half-open).
  const double ts = 0.04;
  const double r_touch = (kPi / 4) / ts;  // ≈ 19.63 rad/s, SPEC §2
  EXPECT_EQ(fromRate(ring(), r_touch, ts).edgeCount(), 24);
  EXPECT_EQ(fromRate(ring(), 19.6, ts).edgeCount(), 24);
  const PartitionGraph wide = fromRate(ring(), r_touch * (1 + 1e-6), ts);
  EXPECT_EQ(wide.edgeCount(), 40);
  EXPECT_TRUE(wide.hasEdge(7, 1));
  EXPECT_TRUE(wide.hasEdge(1, 7));
  EXPECT_TRUE(wide.hasEdge(6, 0));
  // δ = 0: neighbours only touch, so only the self-loops remain; any δ > 0 reaches them.
  const PartitionGraph still = fromRate(ring(), 0.0, ts);
  EXPECT_EQ(still.edgeCount(), 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(still.successors(i), std::vector<int>{i});
  EXPECT_EQ(fromRate(ring(), 1e-6, ts).edgeCount(), 24);
  // δ ≥ π reaches every cell of the circle.
  EXPECT_EQ(fromRate(ring(), 4.0, 1.0).edgeCount(), 64);
}

TEST(PartitionGraph, IntervalPartitionDoesNotWrap) {
  const Fixture f = makePartition({0, 1, 2, 3, 4}, false);
  const PartitionGraph g = fromRate(f, 0.5, 1.0);
  EXPECT_EQ(g.edgeCount(), 4 + 6);
  EXPECT_FALSE(g.hasEdge(0, 3));
  EXPECT_FALSE(g.hasEdge(3, 0));
  EXPECT_EQ(g.successors(0), (std::vector<int>{0, 1}));
  EXPECT_EQ(g.successors(3), (std::vector<int>{2, 3}));
  // δ = 1 touches cells i ± 2 only at a boundary: no edge; just above: edge.
  EXPECT_FALSE(fromRate(f, 1.0, 1.0).hasEdge(0, 2));
  EXPECT_TRUE(fromRate(f, 1.0 + 1e-6, 1.0).hasEdge(0, 2));
  EXPECT_EQ(fromRate(f, 10.0, 1.0).edgeCount(), 16);
  // The same boundaries on S¹ (span 4 ≠ 2π) are rejected.
  EXPECT_THROW(PartitionGraph(makePartition({0, 1, 2, 3, 4}, true).coords, {}, {}), InputError);
}

TEST(PartitionGraph, SubsetOfCellsKeepsFullPartitionIds) {
  const PartitionGraph g = fromRate(ring({7, 0, 1}), 3.0, 0.04);
  EXPECT_EQ(g.ids(), (std::vector<int>{0, 1, 7}));
  EXPECT_EQ(g.edgeCount(), 7);
  EXPECT_EQ(g.successors(7), (std::vector<int>{0, 7}));
  EXPECT_EQ(g.successors(0), (std::vector<int>{0, 1, 7}));
  EXPECT_EQ(g.successors(1), (std::vector<int>{0, 1}));
  EXPECT_FALSE(g.hasNode(2));
  EXPECT_THROW((void)g.node(2), std::out_of_range);
}

// Soundness of the rate-bound rule against simulation: every sampled one-step transition
// θ → θ + d (|d| ≤ δ) of random non-uniform partitions lands in a successor cell.
TEST(PartitionGraph, RateBoundEdgesContainEverySampledTransition) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const bool wrap = trial % 2 == 0;
    const int cells = 2 + trial % 7;
    std::vector<double> w;
    for (int k = 0; k < cells; ++k) w.push_back(0.2 + u01(rng));
    double total = 0;
    for (double x : w) total += x;
    const double span = wrap ? 2 * kPi : 5.0;
    std::vector<double> b{-1.0 + u01(rng)};
    for (double x : w) b.push_back(b.back() + x * span / total);
    if (wrap) b.back() = b.front() + 2 * kPi;
    const Fixture f = makePartition(b, wrap);
    const double delta = 1.5 * u01(rng);
    const PartitionGraph g = fromRate(f, delta, 1.0);
    for (int s = 0; s < 2000; ++s) {
      const double x0 = b.front() + u01(rng) * (b.back() - b.front());
      const double x1 = x0 + delta * (2 * u01(rng) - 1);
      const int c0 = g.cellOf(state(x0));
      const int c1 = g.cellOf(state(x1));
      ASSERT_GE(c0, 0);
      if (c1 < 0) {
        ASSERT_FALSE(wrap);  // only an interval partition can be left
        continue;
      }
      ASSERT_TRUE(g.hasEdge(c0, c1)) << "trial " << trial << ": " << x0 << " -> " << x1 << " is " << c0 << " -> " << c1;
    }
  }
}

TEST(PartitionGraph, CellOfUsesHalfOpenCellsWithWrap) {
  const PartitionGraph g = fromRate(ring(), 3.0, 0.04);
  EXPECT_EQ(g.cellOf(state(0.0)), 0);
  EXPECT_EQ(g.cellOf(state(kPi / 8)), 1);          // boundary belongs to the upper cell
  EXPECT_EQ(g.cellOf(state(kPi / 8 - 1e-12)), 0);
  EXPECT_EQ(g.cellOf(state(-kPi / 8)), 0);
  EXPECT_EQ(g.cellOf(state(-kPi / 8 - 1e-12)), 7);
  EXPECT_EQ(g.cellOf(state(-kPi / 4)), 7);
  EXPECT_EQ(g.cellOf(state(2 * kPi)), 0);
  EXPECT_EQ(g.cellOf(state(kPi)), 4);
  EXPECT_EQ(g.cellOf(state(-kPi)), 4);
  EXPECT_EQ(g.cellOf(state(100 * kPi + 0.1)), 0);
  EXPECT_EQ(g.cellOf(state(-7 * kPi / 4)), 1);
  EXPECT_EQ(g.cellOf(state(std::nan(""))), -1);
  // Equal cells with midpoint centres: the containing cell is the nearest Θ (with wrap).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-20.0, 20.0);
  for (int k = 0; k < 1000; ++k) {
    const double th = d(rng);
    int best = -1;
    double bestd = 1e9;
    for (const auto& n : g.nodes()) {
      const double dist = std::abs(std::remainder(th - n.theta[0], 2 * kPi));
      if (dist < bestd) bestd = dist, best = n.id;
    }
    EXPECT_EQ(g.cellOf(state(th)), best) << th;
  }
  const PartitionGraph sub = fromRate(ring({7, 0, 1}), 3.0, 0.04);
  EXPECT_EQ(sub.nodeOf(state(-0.5)), std::optional<int>(7));
  EXPECT_EQ(sub.nodeOf(state(kPi / 2)), std::nullopt);
  EXPECT_EQ(sub.cellOf(state(kPi / 2)), 2);
  const PartitionGraph line = fromRate(makePartition({0, 1, 2}, false), 1.0, 0.1);
  EXPECT_EQ(line.cellOf(state(-0.1)), -1);
  EXPECT_EQ(line.cellOf(state(2.0)), -1);  // upper end is open
  EXPECT_EQ(line.cellOf(state(1.999)), 1);
}

TEST(PartitionGraph, WalkFromTrajectoryMapsAndRejects) {
  const PartitionGraph g = fromRate(ring(), 3.0, 0.04);
  std::vector<VectorXd> xs;
  for (int k = 0; k <= 20; ++k) xs.push_back(state(-0.6 + 0.06 * k));  // 7 → 0 → 1
  WalkCheck check;
  const std::vector<int> walk = g.walkFromTrajectory(xs, &check);
  ASSERT_TRUE(check.ok()) << check.message;
  ASSERT_EQ(walk.size(), xs.size());
  EXPECT_EQ(walk.front(), 7);
  EXPECT_EQ(walk.back(), 1);
  EXPECT_TRUE(g.validateWalk(walk).ok());

  // A jump over a cell between samples 3 and 4.
  std::vector<VectorXd> jump{state(0.0), state(0.05), state(0.1), state(0.1), state(kPi / 2), state(kPi / 2)};
  const std::vector<int> part = g.walkFromTrajectory(jump, &check);
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(check.sample, 4);
  EXPECT_EQ(check.pair, std::make_pair(0, 2));
  EXPECT_EQ(check.message, "sample 4: edge 0 -> 2 is not in the graph");
  EXPECT_EQ(part, (std::vector<int>{0, 0, 0, 0}));

  // A sample outside the used cells.
  const PartitionGraph sub = fromRate(ring({7, 0, 1}), 3.0, 0.04);
  std::vector<VectorXd> away{state(0.3), state(0.5), state(1.3), state(1.4)};
  (void)sub.walkFromTrajectory(away, &check);
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(check.sample, 2);
  EXPECT_EQ(check.pair, std::make_pair(1, -1));
  EXPECT_EQ(check.message, "sample 2: x[0] = 1.3 is in cell 2, which is not a node of the graph");
}

TEST(PartitionGraph, ValidateWalkNamesSampleAndPair) {
  const PartitionGraph g = fromRate(ring({7, 0, 1}), 3.0, 0.04);
  EXPECT_TRUE(g.validateWalk({7, 7, 0, 1, 1, 0, 7}).ok());
  EXPECT_TRUE(g.validateWalk({}).ok());
  WalkCheck c = g.validateWalk({0, 1, 1, 7});
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.sample, 3);
  EXPECT_EQ(c.pair, std::make_pair(1, 7));
  EXPECT_EQ(c.message, "sample 3: edge 1 -> 7 is not in the graph");
  c = g.validateWalk({0, 0, 4});
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.sample, 2);
  EXPECT_EQ(c.pair, std::make_pair(0, 4));
  EXPECT_EQ(c.message, "sample 2: node 4 is not in the graph");
}

TEST(PartitionGraph, ExplicitEdgesSelfLoopsAndComponents) {
  Fixture f = ring({0, 1, 2, 3});
  const PartitionGraph g(f.coords, f.nodes, {{0, 1}, {1, 0}, {1, 2}, {2, 2}, {2, 3}, {1, 0}});
  EXPECT_EQ(g.edgeCount(), 5);  // the repeated edge counts once
  EXPECT_FALSE(g.hasEdge(0, 0));
  EXPECT_TRUE(g.hasEdge(2, 2));
  EXPECT_EQ(g.predecessors(2), (std::vector<int>{1, 2}));
  const auto scc = g.stronglyConnectedComponents();
  EXPECT_EQ(scc, (std::vector<std::vector<int>>{{0, 1}, {2}, {3}}));
  EXPECT_THROW(PartitionGraph(f.coords, f.nodes, {{0, 5}}), InputError);
  std::vector<Node> dup = f.nodes;
  dup.push_back(f.nodes[0]);
  EXPECT_THROW(PartitionGraph(f.coords, dup, {}), InputError);
  std::vector<Node> bad = f.nodes;
  bad[0].cell_index = {8};  // not a cell of the 8-cell ring
  EXPECT_THROW((void)PartitionGraph::edgesFromRateBound(f.coords, bad, {1.0}, 0.1), InputError);
  bad[0].cell_index = {};
  EXPECT_THROW((void)PartitionGraph::edgesFromRateBound(f.coords, bad, {1.0}, 0.1), InputError);
  EXPECT_THROW((void)PartitionGraph::edgesFromRateBound(f.coords, f.nodes, {1.0, 2.0}, 0.1), InputError);
  EXPECT_THROW((void)PartitionGraph::edgesFromRateBound(f.coords, f.nodes, {1.0}, 0.0), InputError);
  try {
    (void)PartitionGraph(f.coords, f.nodes, {{0, 5}});
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "edges: 0 -> 5: node 5 is not in the graph");
  }
}

TEST(PartitionGraph, SubgraphKeepsEdgesAmongIds) {
  const PartitionGraph g = fromRate(ring(), 3.0, 0.04);
  const PartitionGraph s = g.subgraph({7, 0, 1});
  EXPECT_EQ(s.ids(), (std::vector<int>{0, 1, 7}));
  EXPECT_EQ(s.edgeCount(), 7);
  EXPECT_EQ(s.edges(), fromRate(ring({7, 0, 1}), 3.0, 0.04).edges());
  EXPECT_THROW((void)g.subgraph({0, 9}), InputError);
  // Copies are deep, moves leave a usable target.
  PartitionGraph copy = s;
  PartitionGraph moved = std::move(copy);
  EXPECT_EQ(moved.edgeCount(), 7);
  copy = g;
  EXPECT_EQ(copy.edgeCount(), 24);
}

TEST(PartitionGraph, ChainGraphOfATrajectory) {
  Node proto;
  proto.x_center = VectorXd::Zero(2);
  proto.u_center = VectorXd::Zero(1);
  proto.region = core::Box(VectorXd::Constant(2, -0.1), VectorXd::Constant(2, 0.2));
  proto.input_region = core::Box(VectorXd::Constant(1, -1.0), VectorXd::Constant(1, 1.0));
  proto.L = MatrixXd::Identity(2, 2);
  proto.R = MatrixXd::Identity(1, 1);
  std::vector<VectorXd> xr, ur;
  for (int k = 0; k < 5; ++k) {
    xr.push_back(VectorXd::Constant(2, 1.0 * k));
    ur.push_back(VectorXd::Constant(1, 0.5 * k));
  }
  const PartitionGraph c = PartitionGraph::chain(xr, ur, proto);
  EXPECT_EQ(c.size(), 5);
  EXPECT_EQ(c.edgeCount(), 9);
  EXPECT_EQ(c.successors(2), (std::vector<int>{2, 3}));
  EXPECT_EQ(c.successors(4), (std::vector<int>{4}));
  EXPECT_EQ(c.stronglyConnectedComponents().size(), 5u);
  EXPECT_DOUBLE_EQ(c.node(3).region.lower[0], 2.9);
  EXPECT_DOUBLE_EQ(c.node(3).region.upper[1], 3.2);
  EXPECT_DOUBLE_EQ(c.node(3).input_region.upper[0], 2.5);
  EXPECT_DOUBLE_EQ(c.node(3).u_center[0], 1.5);
  // The walk of a chain is the sample index, held at the last node.
  WalkCheck check;
  const auto walk = c.walkFromTrajectory(std::vector<VectorXd>(7, VectorXd::Zero(2)), &check);
  EXPECT_TRUE(check.ok());
  EXPECT_EQ(walk, (std::vector<int>{0, 1, 2, 3, 4, 4, 4}));
  EXPECT_TRUE(c.validateWalk(walk).ok());
  EXPECT_FALSE(c.validateWalk({0, 2}).ok());
  EXPECT_THROW((void)PartitionGraph::chain({}, {}, proto), InputError);
  EXPECT_THROW((void)PartitionGraph::chain(xr, {ur[0]}, proto), InputError);
}

TEST(PartitionGraph, DotNamesNodesById) {
  const PartitionGraph g = fromRate(ring({7, 0, 1}), 3.0, 0.04);
  const std::string dot = g.toDot();
  EXPECT_NE(dot.find("digraph"), std::string::npos);
  EXPECT_NE(dot.find("7->0"), std::string::npos) << dot;
  EXPECT_NE(dot.find("7->7"), std::string::npos) << dot;
  EXPECT_EQ(dot.find("1->7"), std::string::npos) << dot;
  EXPECT_NE(dot.find("label=\"7"), std::string::npos) << dot;
  std::size_t arrows = 0;
  for (std::size_t p = dot.find("->"); p != std::string::npos; p = dot.find("->", p + 2)) ++arrows;
  EXPECT_EQ(arrows, 7u);
}

}  // namespace
}  // namespace tubewalk::graph
