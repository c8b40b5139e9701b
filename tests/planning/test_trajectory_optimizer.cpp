// Multiple shooting with Ipopt: dynamics residuals against an independent RK4 re-integration,
// bounds, obstacle clearance, warm start, fixed and free final time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/planning/trajectory_optimizer.hpp"

namespace tubewalk::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

OcpProblem forwardProblem() {
  auto model = std::make_shared<core::CrazyflieLongitudinal>();
  OcpProblem p;
  p.model = model;
  p.sample_time = 0.04;
  p.x_start = VectorXd::Zero(6);
  p.x_goal = VectorXd::Zero(6);
  p.x_goal[0] = 1.0;
  p.u_goal = VectorXd(2);
  p.u_goal << model->hoverThrust(), 0.0;
  VectorXd lo(6), up(6);
  lo << -kInf, -kInf, -0.3, -0.1, -0.1, -kInf;
  up << kInf, kInf, 0.3, 0.1, 0.1, kInf;
  p.state_bounds = core::Box(lo, up);
  VectorXd ulo(2), uup(2);
  ulo << 0.0, -3.0;
  uup << 0.6, 3.0;
  p.input_bounds = core::Box(ulo, uup);
  p.state_weight = VectorXd::Zero(6);
  p.state_weight << 0.0, 10.0, 1.0, 1.0, 1.0, 0.0;
  p.input_weight = VectorXd(2);
  p.input_weight << 100.0, 1.0;
  p.time_weight = 0.01;
  p.min_duration = 8.0;
  p.max_duration = 30.0;
  return p;
}

/// Independent check: roll u_ref through core::DiscreteModel (RK4) from each x_ref(k).
double independentResidual(const OcpProblem& p, const Trajectory& tr) {
  const core::DiscreteModel f(p.model, core::Discretization{core::DiscretizationMethod::kRk4, p.substeps, p.sample_time});
  double worst = 0.0;
  for (int k = 0; k < tr.intervals(); ++k)
    worst = std::max(worst, (f.step(tr.x[k], tr.u[k]) - tr.x[k + 1]).lpNorm<Eigen::Infinity>());
  return worst;
}

TEST(TrajectoryOptimizer, ForwardFreeTimeHoverToHover) {
  const OcpProblem p = forwardProblem();
  OcpOptions o;
  o.max_iterations = 400;
  const OcpResult r = optimizeTrajectory(p, o);
  ASSERT_TRUE(isUsable(r.status)) << r.message << "\n" << r.log;
  const Trajectory& tr = r.trajectory;
  EXPECT_NEAR(tr.step, 0.04, 1e-15);
  EXPECT_GE(tr.duration(), p.min_duration - 1e-9);
  EXPECT_LE(tr.duration(), p.max_duration + 1e-9);
  EXPECT_LE((tr.x.front() - p.x_start).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE((tr.x.back() - p.x_goal).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE((tr.u.back() - p.u_goal).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE(independentResidual(p, tr), 1e-6);
  EXPECT_NEAR(independentResidual(p, tr), r.max_dynamics_residual, 1e-12);
  for (std::size_t k = 0; k < tr.u.size(); ++k) {
    EXPECT_TRUE(p.input_bounds.contains(tr.u[k], 1e-9)) << k;
    EXPECT_TRUE(p.state_bounds.contains(tr.x[k], 1e-7)) << k;
  }
  EXPECT_TRUE(r.log.find("phase 2") != std::string::npos);
  std::printf("forward: N = %d, T = %.2f s, iterations %d, %.3f s, residual %.2e\n", tr.intervals(), tr.duration(),
              r.iterations, r.seconds, r.max_dynamics_residual);
}

TEST(TrajectoryOptimizer, ObstacleClearedAtEverySample) {
  OcpProblem p = forwardProblem();
  Obstacle c;
  c.shape = Obstacle::Shape::kCircle;
  c.cx = 0.5;
  c.cz = -0.05;
  c.radius = 0.1;
  c.name = "c";
  p.obstacles = {c};
  p.obstacle_margin = 0.02;
  // Warm start passing above the obstacle (a detour through z = +0.15).
  Trajectory warm;
  warm.step = 0.2;
  for (int k = 0; k <= 75; ++k) {
    VectorXd x = VectorXd::Zero(6);
    const double s = k / 75.0;
    x[0] = s;
    x[1] = 0.15 * std::sin(M_PI * s);
    warm.x.push_back(x);
    warm.u.push_back(p.u_goal);
  }
  OcpOptions o;
  o.max_iterations = 500;
  const OcpResult r = optimizeTrajectory(p, o, &warm);
  ASSERT_TRUE(isUsable(r.status)) << r.message;
  for (const auto& x : r.trajectory.x) EXPECT_GE(c.distance(x[0], x[1]), p.obstacle_margin);
  EXPECT_LE(r.max_obstacle_violation, 0.0);
  EXPECT_LE(independentResidual(p, r.trajectory), 1e-6);
}

TEST(TrajectoryOptimizer, FixedDurationAndSplicedStartInput) {
  OcpProblem p = forwardProblem();
  p.min_duration = p.max_duration = 12.0;
  VectorXd u0(2);
  u0 << p.u_goal[0] + 0.001, 0.01;
  p.u_start = u0;
  OcpOptions o;
  const OcpResult r = optimizeTrajectory(p, o);
  ASSERT_TRUE(isUsable(r.status)) << r.message;
  EXPECT_EQ(r.trajectory.intervals(), 300);
  std::printf("fixed: iterations %d, %.3f s\n", r.iterations, r.seconds);
  EXPECT_LE((r.trajectory.u.front() - u0).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE(independentResidual(p, r.trajectory), 1e-6);
}

TEST(TrajectoryOptimizer, LimitedMemoryHessianReachesTheSameOptimum) {
  // The second-difference Hessian of λᵀf (decision 110) and Ipopt's L-BFGS must find the same
  // local optimum of a short fixed-time hop (100 intervals); the Newton iteration needs far fewer
  // iterations (a wrong Hessian would not: Ipopt's iteration count is its measure).
  OcpProblem p = forwardProblem();
  p.x_goal[0] = 0.2;
  p.min_duration = p.max_duration = 4.0;
  OcpOptions exact;
  exact.tolerance = 1e-9;
  OcpOptions lbfgs = exact;
  lbfgs.exact_hessian = false;
  lbfgs.max_iterations = 3000;
  const OcpResult a = optimizeTrajectory(p, exact);
  const OcpResult b = optimizeTrajectory(p, lbfgs);
  ASSERT_TRUE(isUsable(a.status)) << a.message;
  ASSERT_TRUE(isUsable(b.status)) << b.message;
  EXPECT_NEAR(a.cost, b.cost, 1e-5 * std::abs(a.cost));
  double dx = 0.0;
  for (int k = 0; k <= a.trajectory.intervals(); ++k)
    dx = std::max(dx, (a.trajectory.x[k] - b.trajectory.x[k]).lpNorm<Eigen::Infinity>());
  EXPECT_LE(dx, 1e-3);
  EXPECT_LT(a.iterations, b.iterations);
  EXPECT_LE(a.iterations, 25) << a.log;
  std::printf("exact Hessian: %d iterations, L-BFGS %d\n", a.iterations, b.iterations);
}

TEST(TrajectoryOptimizer, ShootingOnBlocksOfSamplesIsAReferenceAtTs) {
  // Intervals of 4 samples (decision 110): the solution, expanded to T_s, satisfies the T_s RK4
  // map at every sample (independent re-integration), holds its input over every block, keeps the
  // state bounds at the intermediate samples, and its cost is near the T_s-grid optimum.
  OcpProblem p = forwardProblem();
  p.min_duration = p.max_duration = 12.0;
  VectorXd u0(2);
  u0 << p.u_goal[0] + 0.001, 0.01;
  p.u_start = u0;
  OcpOptions fine;
  OcpOptions blocks = fine;
  blocks.block = 4;
  const OcpResult a = optimizeTrajectory(p, fine);
  const OcpResult b = optimizeTrajectory(p, blocks);
  ASSERT_TRUE(isUsable(a.status)) << a.message;
  ASSERT_TRUE(isUsable(b.status)) << b.message;
  EXPECT_NE(b.message.find("75 intervals of 4 T_s, 300 samples"), std::string::npos) << b.message;
  const Trajectory& tr = b.trajectory;
  ASSERT_EQ(tr.intervals(), 300);
  EXPECT_NEAR(tr.step, p.sample_time, 1e-15);
  EXPECT_LE(independentResidual(p, tr), 1e-6);
  EXPECT_NEAR(independentResidual(p, tr), b.max_dynamics_residual, 1e-12);
  EXPECT_LE((tr.u.front() - u0).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE((tr.x.back() - p.x_goal).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE((tr.u.back() - p.u_goal).lpNorm<Eigen::Infinity>(), 1e-12);
  for (int k = 0; k < tr.intervals(); ++k) {
    EXPECT_EQ(tr.u[k], tr.u[4 * (k / 4)]) << k;
    EXPECT_TRUE(p.input_bounds.contains(tr.u[k], 1e-9)) << k;
    EXPECT_TRUE(p.state_bounds.contains(tr.x[k], 1e-7)) << k;
  }
  // The cost is evaluated on the nodes (weight 4 T_s each), so it is close to, not equal to, the
  // T_s-grid one.
  EXPECT_NEAR(b.cost, a.cost, 0.1 * std::abs(a.cost));
  std::printf("blocks of 4: iterations %d (T_s grid %d), cost %.6g (T_s grid %.6g), residual %.2e\n", b.iterations,
              a.iterations, b.cost, a.cost, b.max_dynamics_residual);
}

TEST(TrajectoryOptimizer, BlocksThatLeaveTheBoundsBetweenNodesFallBackToTheTsGrid) {
  // Blocks of 25 samples (1 s of held input) without a margin on the nodes: the intermediate
  // samples of the expansion leave the velocity bound, so the T_s grid is solved from the
  // expansion; the result is a T_s-grid solution inside the bounds at every sample.
  OcpProblem p = forwardProblem();
  p.min_duration = p.max_duration = 12.0;
  OcpOptions o;
  o.block = 25;
  o.block_state_margin = 0.0;
  const OcpResult r = optimizeTrajectory(p, o);
  ASSERT_TRUE(isUsable(r.status)) << r.message;
  EXPECT_NE(r.log.find("an intermediate sample leaves the bounds"), std::string::npos) << r.log.substr(0, 2000);
  EXPECT_NE(r.message.find("T_s grid, 300 intervals"), std::string::npos) << r.message;
  ASSERT_EQ(r.trajectory.intervals(), 300);
  EXPECT_LE(independentResidual(p, r.trajectory), 1e-6);
  for (const auto& x : r.trajectory.x) EXPECT_TRUE(p.state_bounds.contains(x, 1e-7));
}

TEST(TrajectoryOptimizer, BlocksThatDoNotDivideAFixedDurationUseTheTsGrid) {
  OcpProblem p = forwardProblem();
  p.min_duration = p.max_duration = 12.0;  // 300 samples: not a multiple of 7
  OcpOptions o;
  o.block = 7;
  const OcpResult r = optimizeTrajectory(p, o);
  ASSERT_TRUE(isUsable(r.status)) << r.message;
  EXPECT_NE(r.message.find("T_s grid, 300 intervals"), std::string::npos) << r.message;
  EXPECT_LE(independentResidual(p, r.trajectory), 1e-6);
}

TEST(TrajectoryOptimizer, ReportsIterationBudget) {
  OcpProblem p = forwardProblem();
  p.min_duration = p.max_duration = 12.0;
  OcpOptions o;
  o.max_iterations = 2;
  const OcpResult r = optimizeTrajectory(p, o);
  EXPECT_EQ(r.status, OcpStatus::kMaxIterations) << r.message;
  EXPECT_FALSE(isUsable(r.status));
}

TEST(TrajectoryOptimizer, RejectsBadProblem) {
  OcpProblem p = forwardProblem();
  p.x_goal = VectorXd::Zero(3);
  EXPECT_THROW((void)optimizeTrajectory(p, OcpOptions{}), InputError);
}

}  // namespace
}  // namespace tubewalk::planning
