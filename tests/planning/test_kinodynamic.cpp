// OMPL kinodynamic planning: validity of every propagated sample, goal region, statuses, and
// the Ipopt refinement warm-started from the OMPL path.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/planning/kinodynamic.hpp"
#include "tubewalk/planning/trajectory_optimizer.hpp"

namespace tubewalk::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

KinoProblem slalom() {
  auto model = std::make_shared<core::CrazyflieLongitudinal>();
  KinoProblem p;
  p.model = model;
  p.x_start = VectorXd::Zero(6);
  p.x_goal = VectorXd::Zero(6);
  p.x_goal[0] = 1.2;
  p.goal_tolerance = VectorXd(6);
  p.goal_tolerance << 0.08, 0.08, kInf, kInf, kInf, kInf;
  p.u_goal = VectorXd(2);
  p.u_goal << model->hoverThrust(), 0.0;
  VectorXd lo(6), up(6);
  lo << -0.2, -0.4, -0.3, -0.1, -0.1, -kInf;
  up << 1.4, 0.4, 0.3, 0.1, 0.1, kInf;
  p.state_bounds = core::Box(lo, up);
  VectorXd ulo(2), uup(2);
  ulo << model->hoverThrust() - 0.01, -0.1;
  uup << model->hoverThrust() + 0.01, 0.1;
  p.input_bounds = core::Box(ulo, uup);
  Obstacle c;
  c.name = "circle";
  c.cx = 0.4;
  c.radius = 0.1;
  Obstacle b;
  b.name = "box";
  b.shape = Obstacle::Shape::kBox;
  b.cx = 0.8;
  b.hx = 0.05;
  b.hz = 0.1;
  p.obstacles = {c, b};
  p.obstacle_margin = 0.02;
  p.certified = [](const VectorXd& x) { return std::abs(x[2]) < 3.0 * M_PI / 8.0; };
  return p;
}

TEST(Kinodynamic, SstFindsPathAroundTwoObstacles) {
  const KinoProblem p = slalom();
  KinoOptions o;
  o.iterations = 50000;
  o.seconds = 60.0;
  const KinoResult r = planKinodynamic(p, o);
  std::printf("%s, %.3f s\n", r.message.c_str(), r.seconds);
  ASSERT_TRUE(r.status == KinoStatus::kExact) << r.message;
  const core::DiscreteModel f(p.model, core::Discretization{core::DiscretizationMethod::kRk4, 1, 0.04});
  for (int k = 0; k <= r.path.intervals(); ++k) {
    EXPECT_TRUE(isValidState(p, r.path.x[k])) << k << ": " << invalidReason(p, r.path.x[k]);
    if (k < r.path.intervals()) {
      EXPECT_LE((f.step(r.path.x[k], r.path.u[k]) - r.path.x[k + 1]).lpNorm<Eigen::Infinity>(), 1e-12);
      EXPECT_TRUE(p.input_bounds.contains(r.path.u[k], 1e-12));
    }
  }
  EXPECT_LE(r.goal_distance, 1.0);
  EXPECT_NE(r.log.find("[ompl"), std::string::npos) << "OMPL's messages are captured";
}

TEST(Kinodynamic, RrtPathWarmStartsIpoptRefinement) {
  const KinoProblem kp = slalom();
  KinoOptions o;
  o.planner = KinoPlanner::kRrt;
  o.iterations = 50000;
  o.seconds = 60.0;
  const KinoResult kr = planKinodynamic(kp, o);
  ASSERT_TRUE(kr.status == KinoStatus::kExact || kr.status == KinoStatus::kApproximate) << kr.message;

  OcpProblem p;
  p.model = kp.model;
  p.x_start = kp.x_start;
  p.x_goal = kp.x_goal;
  p.goal_free = {false, false, false, false, false, true};
  p.u_goal = kp.u_goal;
  p.state_bounds = kp.state_bounds;
  VectorXd ulo(2), uup(2);
  ulo << 0.0, -3.0;
  uup << 0.6, 3.0;
  p.input_bounds = core::Box(ulo, uup);
  p.obstacles = kp.obstacles;
  p.obstacle_margin = kp.obstacle_margin;
  p.state_weight = VectorXd::Zero(6);
  p.state_weight << 0.0, 0.0, 1.0, 1.0, 1.0, 0.0;
  p.input_weight = VectorXd(2);
  p.input_weight << 100.0, 1.0;
  p.time_weight = 0.01;
  p.min_duration = 10.0;
  p.max_duration = 40.0;
  const OcpResult r = optimizeTrajectory(p, OcpOptions{}, &kr.path);
  ASSERT_TRUE(isUsable(r.status)) << r.message;
  for (const auto& x : r.trajectory.x)
    for (const auto& ob : p.obstacles) EXPECT_GE(ob.distance(x[0], x[1]), p.obstacle_margin);
  EXPECT_LE(r.max_dynamics_residual, 1e-6);
  EXPECT_LE((r.trajectory.x.back().head(5) - p.x_goal.head(5)).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(Kinodynamic, GoalInsideObstacleIsInvalidGoal) {
  KinoProblem p = slalom();
  p.x_goal[0] = 0.4;
  const KinoResult r = planKinodynamic(p, KinoOptions{});
  EXPECT_EQ(r.status, KinoStatus::kInvalidGoal);
  EXPECT_NE(r.message.find("circle"), std::string::npos) << r.message;
}

TEST(Kinodynamic, StartOutsideCertifiedCellsIsInvalidStart) {
  KinoProblem p = slalom();
  p.certified = [](const VectorXd& x) { return x[2] > 0.5; };
  const KinoResult r = planKinodynamic(p, KinoOptions{});
  EXPECT_EQ(r.status, KinoStatus::kInvalidStart);
  EXPECT_NE(r.message.find("certified"), std::string::npos) << r.message;
}

TEST(Kinodynamic, EnclosedGoalSpendsIterationBudget) {
  KinoProblem p = slalom();
  // A wall across the whole sampling box: the goal side is unreachable.
  Obstacle wall;
  wall.name = "wall";
  wall.shape = Obstacle::Shape::kBox;
  wall.cx = 1.0;
  wall.hx = 0.03;
  wall.hz = 1.0;
  p.obstacles.push_back(wall);
  KinoOptions o;
  o.iterations = 3000;
  o.seconds = 60.0;
  const KinoResult r = planKinodynamic(p, o);
  EXPECT_NE(r.status, KinoStatus::kExact) << r.message;
  EXPECT_LE(r.iterations, o.iterations + 1);
}

}  // namespace
}  // namespace tubewalk::planning
