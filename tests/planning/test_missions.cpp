// Missions end to end: loading, planning, reference checks (independent RK4 re-integration,
// bounds, obstacles, cells and walk), unreachable goals, refusal with the sample index, replanning.
#include <gtest/gtest.h>
#include <sanitizer.hpp>

#include <cmath>
#include <fstream>
#include <set>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/planner.hpp"

namespace tubewalk::planning {
namespace {

const std::string kMissions = std::string(TUBEWALK_SOURCE_DIR) + "/examples/missions/";

double reintegrationResidual(const Mission& m, const core::Reference& r) {
  const core::DiscreteModel f(m.problem.model, core::Discretization{core::DiscretizationMethod::kRk4, 1,
                                                                     m.problem.discretization.sample_time});
  double worst = 0.0;
  for (int k = 0; k + 1 < r.size(); ++k)
    worst = std::max(worst, (f.step(r.x[k], r.u[k]) - r.x[k + 1]).lpNorm<Eigen::Infinity>());
  return worst;
}

TEST(Missions, ForwardHoverToHoverOnCells701) {
  const Mission m = loadMission(kMissions + "crazyflie_forward.yaml");
  const PlanResult r = planMission(m);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const core::Reference& ref = r.reference;
  const auto& model = *m.problem.model;
  // Start and end at hover within 1e-6 (x, z, theta, v_f, v_u; iz is free at the end).
  VectorXd hover_u(2);
  hover_u << 0.034 * 9.81, 0.0;
  EXPECT_LE((ref.x.front() - m.start).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE((ref.x.back().head(5) - m.goal.head(5)).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE((ref.u.back() - hover_u).lpNorm<Eigen::Infinity>(), 1e-9);
  VectorXd xdot(6);
  model.rhs(ref.x.back(), ref.u.back(), xdot);
  EXPECT_LE(xdot.lpNorm<Eigen::Infinity>(), 1e-6) << "the end is a steady state";
  EXPECT_LE(reintegrationResidual(m, ref), 1e-6);
  const std::set<int> cells{7, 0, 1};
  for (int k = 0; k < ref.size(); ++k) {
    EXPECT_GE(ref.u[k][0], 0.0 - 1e-9);
    EXPECT_LE(ref.u[k][0], 0.6 + 1e-9);
    EXPECT_LE(std::abs(ref.u[k][1]), 3.0 + 1e-9);
    EXPECT_TRUE(cells.count(m.problem.graph.cellOf(ref.x[k]))) << k;
    EXPECT_EQ(ref.node[k], m.problem.graph.cellOf(ref.x[k]));
  }
  EXPECT_TRUE(m.problem.graph.validateWalk(ref.node).ok());
  EXPECT_TRUE(r.check.ok) << r.check.message;
  std::printf("forward: %d samples, %.2f s, refine %.3f s, residual %.2e\n", ref.size(), ref.t.back(), r.refine_seconds,
              r.check.max_dynamics_residual);
}

TEST(Missions, ObstacleMissionClearsBothObstacles) {
  const Mission m = loadMission(kMissions + "obstacle.yaml");
  ASSERT_EQ(m.obstacles.size(), 2u);
  ASSERT_TRUE(m.use_planner);
  const PlanResult r = planMission(m);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  ASSERT_TRUE(r.kino.has_value());
  for (int k = 0; k < r.reference.size(); ++k)
    for (const auto& o : m.obstacles)
      EXPECT_GE(o.distance(r.reference.x[k][0], r.reference.x[k][1]), m.obstacle_margin) << k << " " << o.name;
  EXPECT_LE(reintegrationResidual(m, r.reference), 1e-6);
  EXPECT_TRUE(m.problem.graph.validateWalk(r.reference.node).ok());
  std::printf("obstacle: %s; plan %.3f s, refine %.3f s, min clearance %.4f\n", r.message.c_str(), r.plan_seconds,
              r.refine_seconds, r.check.min_obstacle_clearance);
}

Mission withText(const std::string& extra_yaml, const std::string& base = "crazyflie_forward.yaml") {
  std::ifstream in(kMissions + base);
  std::stringstream ss;
  ss << in.rdbuf();
  return parseMission(ss.str() + extra_yaml, "test.yaml", kMissions);
}

/// The forward mission on the paper's 8-cell problem (cells {7, 0, 1}) instead of the one-node tube
/// problem it flies by default: for the tests of certified-cell logic across several cells.
Mission forward8Cells(const std::string& extra_yaml = "") {
  std::ifstream in(kMissions + "crazyflie_forward.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string tube = "crazyflie_forward_tube.yaml";
  const auto at = text.find("problem: ../problems/" + tube);
  EXPECT_NE(at, std::string::npos);
  if (at != std::string::npos) text.replace(text.find(tube, at), tube.size(), "crazyflie_forward.yaml");
  return parseMission(text + extra_yaml, "test.yaml", kMissions);
}

TEST(Missions, GoalInsideObstacleIsInvalidGoal) {
  const Mission m = withText("obstacles:\n  - {name: rock, circle: {center: [1.0, 0.0], radius: 0.1}}\n");
  const PlanResult r = planMission(m);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal) << r.message;
  EXPECT_NE(r.message.find("rock"), std::string::npos) << r.message;
}

TEST(Missions, GoalOutsideCertifiedCellsIsInvalidGoal) {
  Mission m = forward8Cells("cells: [1]\n");
  m.state_bounds.lower[2] = -1.0;
  m.state_bounds.upper[2] = 1.0;
  m.start[2] = 0.5;  // pitched start in cell 1; the hover goal lies in cell 0
  const PlanResult r = planMission(m);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal) << r.message;
  EXPECT_NE(r.message.find("certified"), std::string::npos) << r.message;
}

TEST(Missions, UnreachableBehindWallSpendsBudget) {
  Mission m = withText("obstacles:\n  - {name: wall, box: {center: [0.5, 0.0], half_size: [0.03, 2.0]}}\n");
  m.use_planner = true;
  // The sanitizer tree spends a smaller budget (48 s for 3000 iterations there, 11 s in Release;
  // decision 146): the same exhaustion path.
  const unsigned budget = TUBEWALK_TEST_ASAN ? 1000u : 3000u;
  m.planner.iterations = budget;
  m.planner.seconds = 30.0;
  m.planner_inputs.lower << 0.3235, -0.1;
  m.planner_inputs.upper << 0.3435, 0.1;
  const PlanResult r = planMission(m);
  EXPECT_NE(r.status, PlanStatus::kOk) << r.message;
  ASSERT_TRUE(r.kino.has_value());
  EXPECT_LE(r.kino->iterations, budget + 1);
}

TEST(Missions, BadMissionFieldsNameFileLineAndRule) {
  try {
    (void)parseMission("problem: ../problems/crazyflie_forward.yaml\ngoal: {x: 1}\nduration: {min: 5}\nfloor: low\n",
                       "test.yaml", kMissions);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "test.yaml");
    EXPECT_GT(e.line(), 1);
    EXPECT_EQ(e.field(), "floor");
    EXPECT_NE(std::string(e.what()).find("number"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)withText("bogus: 1\n"), InputError);
  EXPECT_THROW((void)withText("floor: -1\n"), InputError);  // duplicate key
  EXPECT_THROW((void)parseMission("problem: ../problems/crazyflie_forward.yaml\ngoal: {x: 1, z: 0.3}\nduration: {min: 5}\n",
                                  "t.yaml", kMissions),
               InputError);  // z != 0 is no hover steady state (iz grows)
  EXPECT_THROW((void)parseMission("problem: nowhere.yaml\ngoal: {x: 1}\nduration: {min: 5}\n", "t.yaml", kMissions),
               InputError);
}

TEST(Missions, DuplicateKeysInsideMappingsAreErrors) {
  // Issue 16: `goal: {x: 1, z: 0, x: 7}` planned to x = 1 with exit 0.
  try {
    (void)parseMission("problem: ../problems/crazyflie_forward.yaml\ngoal: {x: 1, z: 0, x: 7}\nduration: {min: 5}\n",
                       "dup.yaml", kMissions);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "dup.yaml:2: goal.x: x: duplicate key");
  }
  EXPECT_THROW((void)parseMission("problem: ../problems/crazyflie_forward.yaml\ngoal: {x: \"1\"}\nduration: {min: 5}\n",
                                  "q.yaml", kMissions),
               InputError);  // quoted number
  EXPECT_THROW((void)parseMission("problem: ../problems/crazyflie_forward.yaml\ngoal: {x: 0x1}\nduration: {min: 5}\n",
                                  "h.yaml", kMissions),
               InputError);  // hex
}

const std::string kStageWeightsHead =
    "problem: ../problems/crazyflie_forward.yaml\ngoal: {x: 1}\nduration: {min: 10}\nstage_weights:\n";

InputError stageWeightsError(const std::string& body) {
  try {
    (void)parseMission(kStageWeightsHead + body, "sw.yaml", kMissions);
  } catch (const InputError& e) {
    return e;
  }
  return InputError("", "", "no error");
}

TEST(Missions, StageWeightPhasesParseByName) {
  const Mission m = parseMission(kStageWeightsHead +
                                     "  ramp: 1.5\n  phases:\n"
                                     "    - {name: accurate, input: {T: 0.05, omega: 0.1}}\n"
                                     "    - {name: gentle, from: 4.0, state: {x: 0.2, iz: 0.5}}\n",
                                 "sw.yaml", kMissions);
  ASSERT_EQ(m.stage_weights.phases.size(), 2u);
  EXPECT_DOUBLE_EQ(m.stage_weights.ramp, 1.5);
  const MissionWeightPhase& a = m.stage_weights.phases[0];
  const MissionWeightPhase& b = m.stage_weights.phases[1];
  EXPECT_EQ(a.name, "accurate");
  EXPECT_EQ(a.start, 0.0);
  EXPECT_EQ(a.state_factor, Eigen::VectorXd::Ones(6));
  EXPECT_DOUBLE_EQ(a.input_factor[0], 0.05);
  EXPECT_DOUBLE_EQ(a.input_factor[1], 0.1);
  EXPECT_EQ(b.start, 4.0);
  EXPECT_DOUBLE_EQ(b.state_factor[0], 0.2);  // x
  EXPECT_DOUBLE_EQ(b.state_factor[5], 0.5);  // iz
  EXPECT_DOUBLE_EQ(b.state_factor[1], 1.0);
  EXPECT_EQ(b.input_factor, Eigen::VectorXd::Ones(2));
  EXPECT_EQ(b.line, 8);
  EXPECT_TRUE(loadMission(kMissions + "crazyflie_forward.yaml").stage_weights.phases.empty());
}

TEST(Missions, StageWeightFactorAboveOneIsRefusedWithFileLineFieldValueAndRule) {
  const InputError e = stageWeightsError("  phases:\n    - {name: a}\n    - {from: 2, input: {T: 1.5}}\n");
  EXPECT_EQ(e.file(), "sw.yaml");
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.field(), "stage_weights.phases[1].input.T");
  EXPECT_EQ(e.value(), "1.5");
  EXPECT_NE(e.rule().find("(0, 1]"), std::string::npos) << e.what();
  EXPECT_EQ(stageWeightsError("  phases:\n    - {state: {z: 0}}\n").field(), "stage_weights.phases[0].state.z");
  EXPECT_EQ(stageWeightsError("  phases:\n    - {state: {q: 0.5}}\n").field(), "stage_weights.phases[0].state.q");
  EXPECT_EQ(stageWeightsError("  phases:\n    - {from: 1}\n").field(), "stage_weights.phases[0].from");
  EXPECT_EQ(stageWeightsError("  ramp: 2\n  phases:\n    - {}\n    - {from: 1}\n").field(),
            "stage_weights.phases[1].from");  // closer than the ramp
  EXPECT_EQ(stageWeightsError("  phases:\n    - {}\n    - {}\n").field(), "stage_weights.phases[1].from");
  EXPECT_EQ(stageWeightsError("  phases: []\n").field(), "stage_weights.phases");
  EXPECT_EQ(stageWeightsError("  ramp: -1\n  phases:\n    - {}\n").field(), "stage_weights.ramp");
}

TEST(Missions, ReferenceLeavingCellsIsRefusedWithSampleIndex) {
  const Mission m = loadMission(kMissions + "crazyflie_forward.yaml");
  const PlanResult r = planMission(m);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const ReferenceCheck only0 = checkReference(m, {0}, r.reference);
  EXPECT_TRUE(only0.ok) << "a small-pitch forward flight stays in cell 0: " << only0.message;
  core::Reference bad = r.reference;
  bad.node[120] = 1;
  const ReferenceCheck c = checkReference(m, {7, 0, 1}, bad);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.sample, 120);
  EXPECT_NE(c.message.find("sample 120"), std::string::npos) << c.message;
  const ReferenceCheck c2 = checkReference(m, {7, 1}, r.reference);
  EXPECT_FALSE(c2.ok);
  EXPECT_EQ(c2.sample, 0);
  EXPECT_NE(c2.message.find("certified"), std::string::npos) << c2.message;
}

TEST(Missions, ReplanSplicesWithoutJump) {
  const Mission m = loadMission(kMissions + "crazyflie_forward.yaml");
  const PlanResult r = planMission(m);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const double t_replan = 4.01;
  ReplanBudget b;
  b.min_duration = 2.0;
  const PlanResult s = replan(m, nullptr, r.reference, t_replan, 0.6, 0.0, b);
  ASSERT_EQ(s.status, PlanStatus::kOk) << s.message;
  const int ks = static_cast<int>(std::ceil(t_replan / 0.04 - 1e-9));
  ASSERT_GT(s.reference.size(), ks);
  for (int k = 0; k <= ks; ++k) {
    EXPECT_EQ(s.reference.t[k], r.reference.t[k]);
    EXPECT_LE((s.reference.x[k] - r.reference.x[k]).lpNorm<Eigen::Infinity>(), 1e-12) << k;
    EXPECT_LE((s.reference.u[k] - r.reference.u[k]).lpNorm<Eigen::Infinity>(), 1e-12) << k;
  }
  EXPECT_LE(reintegrationResidual(m, s.reference), 1e-6) << "no jump: the dynamics hold across the splice";
  EXPECT_NEAR(s.reference.x.back()[0], 0.6, 1e-6);
  EXPECT_TRUE(s.check.ok) << s.check.message;
  EXPECT_THROW((void)replan(m, nullptr, r.reference, t_replan, 0.6, 0.2, b), InputError);
}

}  // namespace
}  // namespace tubewalk::planning

namespace tubewalk::planning {
namespace {

core::DesignArtifact designFor(const Mission& m) {
  core::DesignArtifact d;
  d.problem_hash = m.problem.hash;
  d.problem_file = m.problem_file;
  for (int id : {7, 0, 1}) {
    core::NodeDesign nd;
    nd.id = id;
    nd.K = MatrixXd::Zero(2, 6);
    d.nodes.push_back(nd);
  }
  return d;
}

TEST(Missions, CertifiedCellsFromDesign) {
  const Mission m = forward8Cells();
  core::DesignArtifact d = designFor(m);
  d.feasible = true;
  EXPECT_EQ(certifiedCells(m, &d), (std::vector<int>{7, 0, 1}));
  d.feasible = false;
  d.infeasible_nodes = {7};
  EXPECT_EQ(certifiedCells(m, &d), (std::vector<int>{0, 1}));
  // Pitch bound from the contiguous certified cells around the start: cells 0 and 1 give
  // [-pi/8, 3pi/8), intersected with the mission's [-0.2, 0.2].
  const core::Box b = referenceStateBounds(m, {0, 1});
  EXPECT_NEAR(b.lower[2], -0.2, 1e-12);
  Mission wide = m;
  wide.state_bounds.lower[2] = -1.5;
  wide.state_bounds.upper[2] = 1.5;
  const core::Box bw = referenceStateBounds(wide, {0, 1});
  EXPECT_NEAR(bw.lower[2], -M_PI / 8, 1e-5);
  EXPECT_NEAR(bw.upper[2], 3 * M_PI / 8, 1e-5);
  const core::Box b3 = referenceStateBounds(wide, {7, 0, 1});
  EXPECT_NEAR(b3.lower[2], -3 * M_PI / 8, 1e-5);
  d.problem_hash = "0123456789abcdef";
  EXPECT_THROW((void)certifiedCells(m, &d), InputError);
  // A design that certifies nothing: a clear status, not a crash.
  core::DesignArtifact none = designFor(m);
  none.infeasible_nodes = {7, 0, 1};
  const PlanResult r = planMission(m, &none);
  EXPECT_EQ(r.status, PlanStatus::kInvalidStart);
  EXPECT_NE(r.message.find("certified"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace tubewalk::planning

namespace tubewalk::planning {
namespace {

// ---- u_ref within u_center ± input_error (the tube design's sampled box, decision 47) ----

double maxInputErrorExcess(const Mission& m, const core::Reference& r) {
  double worst = -1.0;
  for (int k = 0; k < r.size(); ++k) {
    const core::Box b = referenceInputBox(m.problem, r.node[k]);
    worst = std::max(worst, std::max((b.lower - r.u[k]).maxCoeff(), (r.u[k] - b.upper).maxCoeff()));
  }
  return worst;
}

TEST(ReferenceInputs, PlannedReferenceKeepsUrefWithinInputErrorOfItsNode) {
  Mission m = loadMission(kMissions + "crazyflie_forward.yaml");  // tube problem: T ± 0.05 N, omega ± 0.6 rad/s
  const PlanResult free = planMission(m);
  ASSERT_EQ(free.status, PlanStatus::kOk) << free.message;
  EXPECT_LE(maxInputErrorExcess(m, free.reference), 1e-9);
  double max_omega = 0.0;
  for (const auto& u : free.reference.u) max_omega = std::max(max_omega, std::abs(u[1]));
  ASSERT_GT(max_omega, 1e-3);
  // Half the pitch rate the flight used: the bound is active, and Ipopt must honour it.
  m.problem.bounds.input_error[1] = 0.5 * max_omega;
  const ReferenceCheck refused = checkReference(m, {0}, free.reference);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.message.find("input omega"), std::string::npos) << refused.message;
  EXPECT_NE(refused.message.find("input_error"), std::string::npos) << refused.message;
  EXPECT_GT(refused.max_input_error_violation, 0.0);
  const PlanResult bounded = planMission(m);
  ASSERT_EQ(bounded.status, PlanStatus::kOk) << bounded.message;
  EXPECT_TRUE(bounded.check.ok) << bounded.check.message;
  EXPECT_LE(bounded.check.max_input_error_violation, 1e-9);
  double bounded_omega = 0.0;
  for (const auto& u : bounded.reference.u) bounded_omega = std::max(bounded_omega, std::abs(u[1]));
  EXPECT_LE(bounded_omega, 0.5 * max_omega + 1e-9);
  EXPECT_GT(bounded_omega, 0.45 * max_omega) << "the bound is active";
  std::printf("omega: free max %.4f rad/s, bounded to %.4f: max %.4f\n", max_omega, 0.5 * max_omega, bounded_omega);
}

TEST(ReferenceInputs, ViolationNamesSampleNodeInputValueAndRule) {
  const Mission m = loadMission(kMissions + "crazyflie_forward.yaml");
  core::Reference r;
  r.state_names = m.problem.model->stateNames();
  r.input_names = m.problem.model->inputNames();
  for (int k = 0; k < 4; ++k) {
    r.t.push_back(0.04 * k);
    r.x.push_back(VectorXd::Zero(6));
    r.u.push_back(m.problem.graph.node(0).u_center);
    r.node.push_back(0);
  }
  EXPECT_EQ(referenceInputErrorViolation(m.problem, r), "");
  r.u[2][0] += 0.06;  // T ± 0.05 N
  int k = -1;
  const std::string why = referenceInputErrorViolation(m.problem, r, &k);
  EXPECT_EQ(k, 2);
  EXPECT_EQ(why.rfind("sample 2 (node 0): input T = ", 0), 0u) << why;
  EXPECT_NE(why.find("u_center ± input_error"), std::string::npos) << why;
  EXPECT_NE(why.find("bounds.input_error.T of " + m.problem.file), std::string::npos) << why;
}

TEST(ReferenceInputs, InputErrorOutsideTheMissionInputBoundsIsAnInputError) {
  Mission m = loadMission(kMissions + "crazyflie_forward.yaml");
  m.input_bounds.lower[0] = 0.40;  // the node's T box is [0.2835, 0.3835]
  try {
    (void)planMission(m);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "bounds.input_error.T");
    EXPECT_EQ(e.file(), m.problem.file);
    EXPECT_GT(e.line(), 0);
    EXPECT_NE(e.rule().find("mission input_bounds"), std::string::npos) << e.what();
  }
}

// ---- jacobian_ranges ⊖ ΔX degenerate or empty (decision 47) ----

TEST(ReferenceBounds, DegenerateJacobianRangeWarnsWithoutSetsAndHoldsTheStateWithSets) {
  const Mission m = forward8Cells();  // crazyflie_forward.yaml: v ∈ [-0.1, 0.1], ΔX 0.1
  std::vector<std::string> w;
  const core::Box b = referenceStateBounds(m, {7, 0, 1}, false, &w);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].rfind(m.problem.file + ":21: bounds.jacobian_ranges.v_f: [-0.1, 0.1]: ", 0), 0u) << w[0];
  EXPECT_NE(w[0].find("single point 0"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("bounds.jacobian_ranges.v_u"), std::string::npos) << w[1];
  EXPECT_DOUBLE_EQ(b.upper[3], 0.06);  // not clipped: the mission's own bound (--no-sets flights keep flying)
  std::vector<std::string> ws;
  const core::Box bs = referenceStateBounds(m, {7, 0, 1}, true, &ws);
  EXPECT_EQ(ws.size(), 2u);
  EXPECT_EQ(bs.lower[3], 0.0);
  EXPECT_EQ(bs.upper[3], 0.0);
  EXPECT_EQ(bs.upper[4], 0.0);
  // The tube problem (±0.3 ⊖ 0.2) is clipped to ±0.1 without a warning.
  const Mission t = loadMission(kMissions + "crazyflie_forward.yaml");
  std::vector<std::string> wt;
  const core::Box bt = referenceStateBounds(t, {0}, true, &wt);
  EXPECT_TRUE(wt.empty());
  EXPECT_NEAR(bt.upper[3], 0.06, 1e-12);  // mission bound 0.06 inside 0.1
}

TEST(ReferenceBounds, EmptyJacobianRangeIsAnErrorWithTubeSetsOnly) {
  Mission m = forward8Cells();
  m.problem.bounds.jacobian_ranges.lower[3] = -0.05;
  m.problem.bounds.jacobian_ranges.upper[3] = 0.05;
  std::vector<std::string> w;
  (void)referenceStateBounds(m, {7, 0, 1}, false, &w);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("is empty"), std::string::npos) << w[0];
  try {
    (void)referenceStateBounds(m, {7, 0, 1}, true, nullptr);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "bounds.jacobian_ranges.v_f");
    EXPECT_EQ(e.value(), "[-0.05, 0.05]");
    EXPECT_EQ(e.line(), 21);
    EXPECT_NE(e.rule().find("2·state_error"), std::string::npos) << e.what();
  }
  // planMission with a design that has tube sets reaches the same error.
  core::DesignArtifact d = designFor(m);
  d.feasible = true;
  d.sets.computed = true;
  EXPECT_THROW((void)planMission(m, &d), InputError);
}

}  // namespace
}  // namespace tubewalk::planning

namespace tubewalk::planning {
namespace {

// Waypoints (mission `waypoints`): the ring mission's reference passes each of its seven
// positions at its sample and so drives the loop through the 8 heading nodes; the same mission
// without them turns on the spot (x, y stay at the start), so the waypoints are what makes the loop.
TEST(Waypoints, RingMissionDrivesTheLoopThroughEveryHeadingNode) {
  const Mission m = loadMission(kMissions + "unicycle_loop.yaml");
  ASSERT_EQ(m.waypoints.size(), 7u);
  const PlanResult r = planMission(m);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const core::Reference& ref = r.reference;
  const int N = ref.size() - 1;
  for (const auto& w : m.waypoints) {
    const int k = static_cast<int>(std::lround(w.at * N));
    EXPECT_LE(std::abs(ref.x[k][m.position_x] - w.x), w.tolerance + 1e-6) << "waypoint at " << w.at;
    EXPECT_LE(std::abs(ref.x[k][m.position_z] - w.z), w.tolerance + 1e-6) << "waypoint at " << w.at;
  }
  // Runs of one node: 0 1 2 3 4 5 6 7 0, each at least 5 samples.
  std::vector<std::pair<int, int>> runs;
  for (int nd : ref.node) {
    if (runs.empty() || runs.back().first != nd) runs.emplace_back(nd, 0);
    ++runs.back().second;
  }
  ASSERT_EQ(runs.size(), 9u);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].first, static_cast<int>(i % 8));
    EXPECT_GE(runs[i].second, 5) << "node " << runs[i].first;
  }
  EXPECT_TRUE(r.check.ok) << r.check.message;
  EXPECT_LE(reintegrationResidual(m, ref), 1e-6);

  Mission spot = m;
  spot.waypoints.clear();
  const PlanResult s = planMission(spot);
  ASSERT_EQ(s.status, PlanStatus::kOk) << s.message;
  double reach = 0.0;
  for (const auto& x : s.reference.x) reach = std::max(reach, std::hypot(x[m.position_x], x[m.position_z]));
  EXPECT_LT(reach, 0.05) << "without waypoints the reference turns on the spot";
}

TEST(Waypoints, BadWaypointsNameTheFieldAndRule) {
  const std::string head =
      "problem: ../problems/unicycle_ring.yaml\nworkspace: [x, y]\ngoal: {psi: 1.0}\nduration: {min: 5}\n";
  auto fails = [&](const std::string& wp, const std::string& field, const std::string& rule) {
    try {
      (void)parseMission(head + wp, "t.yaml", kMissions);
      ADD_FAILURE() << "no error for " << wp;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_EQ(e.line(), 7) << e.what();
      EXPECT_NE(std::string(e.what()).find(rule), std::string::npos) << e.what();
    }
  };
  fails("waypoints:\n  - {at: 0.5, x: 1, y: 0}\n  - {at: 0.4, x: 1, y: 1}\n", "waypoints[1].at", "increase");
  fails("waypoints:\n  - {at: 0.5, x: 1, y: 0}\n  - {at: 1.0, x: 1, y: 1}\n", "waypoints[1].at", "(0, 1)");
  fails("waypoints:\n  - {at: 0.5, x: 1, y: 0}\n  - {at: 0.7, x: 1, z: 1}\n", "waypoints[1].z", "unknown key");
  fails("waypoints:\n  - {at: 0.5, x: 1, y: 0}\n  - {at: 0.7, x: 1, y: 1, tolerance: -1}\n", "waypoints[1].tolerance",
        ">= 0");
}

}  // namespace
}  // namespace tubewalk::planning
