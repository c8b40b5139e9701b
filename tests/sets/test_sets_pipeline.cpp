// computeTubeSets end to end on the pendulum (a nonlinear model with a 2-vertex Jacobian
// polytope), with Monte-Carlo checks of the nonlinear map against Z_x and X_f.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "sets_test_util.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/pendulum.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

using namespace tubewalk;

namespace {

struct PendulumCase {
  std::shared_ptr<core::DiscreteModel> design_map, plant;
  design::TubeSetInput in;
};

PendulumCase makeCase() {
  PendulumCase c;
  auto model = std::make_shared<core::Pendulum>();
  core::Discretization euler;
  euler.sample_time = 0.05;
  core::Discretization rk4 = euler;
  rk4.method = core::DiscretizationMethod::kRk4;
  rk4.substeps = 4;
  c.design_map = std::make_shared<core::DiscreteModel>(model, euler);
  c.plant = std::make_shared<core::DiscreteModel>(model, rk4);
  const Eigen::Vector2d half(0.3, 1.5);
  design::TubeNodeInput nd;
  nd.ldi.id = 0;
  // A depends on cos φ only (affine), B is constant: the Jacobians at φ = 0 and φ = 0.3 are the
  // vertices of the exact polytope over |φ| ≤ 0.3.
  for (double phi : {0.0, 0.3}) {
    Eigen::MatrixXd A, B;
    c.design_map->jacobians(Eigen::Vector2d(phi, 0.0), Eigen::VectorXd::Zero(1), A, B);
    nd.ldi.vertices.push_back({A, B});
  }
  c.design_map->jacobians(Eigen::Vector2d::Zero(), Eigen::VectorXd::Zero(1), nd.ldi.A_nominal, nd.ldi.B_nominal);
  nd.K = test::dlqr(nd.ldi.A_nominal, nd.ldi.B_nominal, Eigen::Vector2d(10, 1).asDiagonal().toDenseMatrix(),
                    0.1 * Eigen::MatrixXd::Identity(1, 1), &nd.P);
  nd.successors = {0};
  nd.u_ref_range = core::Box(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  nd.region = core::Box::symmetric(half);
  nd.input_region = core::Box::symmetric(Eigen::VectorXd::Constant(1, 3.0));
  c.in.nodes = {nd};
  c.in.state_error = core::Box::symmetric(half);
  // ΔU: any applied input in U (|u − u_ref| ≤ 3 with u_ref = 0); ū then lives in ΔU ⊖ K Z_x.
  c.in.input_error = core::Box::symmetric(Eigen::VectorXd::Constant(1, 3.0));
  c.in.input_limits = core::Box::symmetric(Eigen::VectorXd::Constant(1, 3.0));
  c.in.disturbance = core::Box::symmetric(Eigen::Vector2d(0.001, 0.005));
  c.in.angle_states = {true, false};
  c.in.design_map = c.design_map.get();
  c.in.plant = c.plant.get();
  return c;
}

}  // namespace

TEST(SetsPipeline, PendulumSetsCertifiedAndMonteCarloHolds) {
  design::GlpkLpSolver lp;
  const PendulumCase c = makeCase();
  graph::SetOptions opt;
  const design::TubeSetResult r = design::computeTubeSets(c.in, opt, lp);
  ASSERT_EQ(r.status, design::TubeSetStatus::kCertified) << r.message << "\n" << design::summarizeTubeSets(r, {"phi", "dphi"});
  EXPECT_TRUE(r.rpi_certified);
  EXPECT_LE(r.rpi_worst_violation, 0.0);
  ASSERT_EQ(r.nodes.size(), 1u);
  const design::NodeTubeReport& nd = r.nodes[0];
  EXPECT_TRUE(nd.terminal_invariant && nd.terminal_admissible && nd.terminal_bounded && nd.terminal_nonempty);
  EXPECT_GT(nd.disturbance_sampled.width().maxCoeff(), 0.0);
  const std::string summary = design::summarizeTubeSets(r, {"phi", "dphi"});
  // Every part of W is proved (issue 13): the linearisation error by its second-order remainder
  // (the default sets.w_bound, decision 140), in interval arithmetic.
  EXPECT_NE(summary.find("[PROVED] linearisation remainder (second order)"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("[SAMPLED]"), std::string::npos) << summary;

  std::mt19937 rng(42);
  const Eigen::MatrixXd& K = c.in.nodes[0].K;
  const Eigen::MatrixXd& Ai = c.in.nodes[0].ldi.A_nominal;
  const Eigen::MatrixXd& Bi = c.in.nodes[0].ldi.B_nominal;
  // e⁺ of the nonlinear RK4 plant under random W stays in Z_x.
  const core::HPolytope& Z = r.sets.rpi;
  const core::Box zb = r.rpi_box;
  const core::Box xt(-r.sets.tightened_state.h.tail(2), r.sets.tightened_state.h.head(2));
  for (int k = 0; k < 10000; ++k) {
    const Eigen::VectorXd xbar = test::sampleBox(xt, rng);
    const Eigen::VectorXd ubar = test::sampleBox(nd.input_set, rng);
    const Eigen::VectorXd e = test::samplePolytope(Z, zb, rng);
    const Eigen::VectorXd u = ubar - K * e;
    const Eigen::VectorXd xp = c.plant->step(xbar + e, u) + test::sampleBox(c.in.disturbance, rng);
    const Eigen::VectorXd ep = xp - (Ai * xbar + Bi * ubar);
    ASSERT_TRUE(Z.contains(ep, 1e-12)) << "sample " << k;
  }
  // Nonlinear design map under the auxiliary law from random points of the nominal X_f stays in
  // X_f ⊕ W_mm(X_f), the model-mismatch box over X_f's bounding box.
  const core::HPolytope& Xf = nd.terminal_set;
  const core::Box mm = design::modelMismatchBox(c.in.nodes[0].ldi, nd.terminal_box,
                                                core::Box(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)), true);
  Eigen::VectorXd slack(Xf.rows());
  for (Eigen::Index j = 0; j < Xf.rows(); ++j) slack[j] = mm.support(Xf.H.row(j).transpose());
  EXPECT_LT(slack.maxCoeff(), 0.05 * Xf.h.minCoeff()) << "tolerance not small";
  for (int k = 0; k < 10000; ++k) {
    const Eigen::VectorXd x = test::samplePolytope(Xf, nd.terminal_box, rng);
    const Eigen::VectorXd xp = c.design_map->step(x, -K * x);
    ASSERT_TRUE(((Xf.H * xp - Xf.h - slack).array() <= 1e-12).all()) << "sample " << k;
  }
}

TEST(SetsPipeline, AllVertexTerminalSetHoldsExactlyForTheNonlinearMap) {
  design::GlpkLpSolver lp;
  const PendulumCase c = makeCase();
  graph::SetOptions opt;
  opt.terminal_all_vertices = true;
  const design::TubeSetResult r = design::computeTubeSets(c.in, opt, lp);
  ASSERT_EQ(r.status, design::TubeSetStatus::kCertified) << r.message;
  const design::NodeTubeReport& nd = r.nodes[0];
  std::mt19937 rng(43);
  const Eigen::MatrixXd& K = c.in.nodes[0].K;
  for (int k = 0; k < 10000; ++k) {
    const Eigen::VectorXd x = test::samplePolytope(nd.terminal_set, nd.terminal_box, rng);
    ASSERT_TRUE(nd.terminal_set.contains(c.design_map->step(x, -K * x), 1e-12)) << "sample " << k;
  }
}

TEST(SetsPipeline, EmptyTighteningIsAnInfeasibleResultNamingTheConstraint) {
  design::GlpkLpSolver lp;
  PendulumCase c = makeCase();
  c.in.disturbance = core::Box::symmetric(Eigen::Vector2d(0.05, 0.3));
  const design::TubeSetResult r = design::computeTubeSets(c.in, graph::SetOptions{}, lp);
  EXPECT_EQ(r.status, design::TubeSetStatus::kInfeasible);
  EXPECT_NE(r.message.find("constraint"), std::string::npos) << r.message;
}

// sets.terminal: scaled_tube (decision 160) gives X_f = alpha Z_x without the maximal set's
// growth, and the same family as the fallback the default takes when that growth fails (here
// forced by a row cap of 1): same rows, same alpha, same proofs.
TEST(SetsPipeline, ScaledTubeTerminalIsTheFallbackOfAFailedMaximalSet) {
  design::GlpkLpSolver lp;
  const PendulumCase c = makeCase();
  graph::SetOptions maximal;
  const design::TubeSetResult rm = design::computeTubeSets(c.in, maximal, lp);
  ASSERT_EQ(rm.status, design::TubeSetStatus::kCertified) << rm.message;
  EXPECT_EQ(rm.nodes[0].terminal_scale, 0.0) << "the pendulum's maximal set converges";

  graph::SetOptions scaled;
  scaled.terminal = "scaled_tube";
  const design::TubeSetResult rs = design::computeTubeSets(c.in, scaled, lp);
  ASSERT_EQ(rs.status, design::TubeSetStatus::kCertified) << rs.message;
  const design::NodeTubeReport& ns = rs.nodes[0];
  ASSERT_GT(ns.terminal_scale, 0.0);
  EXPECT_TRUE(ns.terminal_invariant && ns.terminal_admissible && ns.terminal_bounded && ns.terminal_nonempty);
  EXPECT_EQ(rs.proof.terminal_method, "scaled tube alpha_i Z_x");
  EXPECT_NE(rs.message.find("sets.terminal: scaled_tube"), std::string::npos) << rs.message;
  ASSERT_EQ(ns.terminal_set.rows(), rs.sets.rpi.rows());
  EXPECT_TRUE(ns.terminal_set.H == rs.sets.rpi.H);

  graph::SetOptions capped;
  capped.terminal_row_cap = 1;  // the maximal set cannot fit: the default falls back to alpha Z_x
  const design::TubeSetResult rc = design::computeTubeSets(c.in, capped, lp);
  ASSERT_EQ(rc.status, design::TubeSetStatus::kCertified) << rc.message;
  const design::NodeTubeReport& nc = rc.nodes[0];
  EXPECT_NE(rc.message.find("instead"), std::string::npos) << rc.message;
  EXPECT_EQ(nc.terminal_scale, ns.terminal_scale);
  EXPECT_TRUE(nc.terminal_set.H == ns.terminal_set.H);
  EXPECT_TRUE(nc.terminal_set.h == ns.terminal_set.h);
  EXPECT_EQ(rc.proof.terminal.invariance.worst_slack, rs.proof.terminal.invariance.worst_slack);
  EXPECT_EQ(rc.proof.terminal.admissible.worst_slack, rs.proof.terminal.admissible.worst_slack);
}
