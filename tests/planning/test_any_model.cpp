// A mission on a model defined only in this test: a C++ ModelBase registered with
// core::registerModel goes through the problem loader, the design (LMI, certificate, tube sets),
// the planner (workspace: [px, py], names that are not the drone's) and the runtime (the
// Scheduler rebuilds the model by name) and flies to its goal.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/planner.hpp"
#include "tubewalk/runtime/simulator.hpp"

namespace tubewalk {
namespace {

/// A planar point mass with linear drag: p' = v, v' = a − c v.
class PointMass final : public core::ModelBase<PointMass> {
 public:
  [[nodiscard]] std::string name() const override { return "test_point_mass"; }
  [[nodiscard]] const std::vector<core::VariableInfo>& states() const override { return states_; }
  [[nodiscard]] const std::vector<core::VariableInfo>& inputs() const override { return inputs_; }
  [[nodiscard]] std::map<std::string, double> parameters() const override { return {{"drag", drag_}}; }
  [[nodiscard]] std::optional<VectorXd> steadyStateInput(const VectorXd& x) const override {
    if (x.size() != 4 || x.tail(2).lpNorm<Eigen::Infinity>() > 1e-12) return std::nullopt;
    return VectorXd::Zero(2);
  }
  explicit PointMass(double drag) : drag_(drag) {}
  template <class S>
  void dynamics(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const {
    xdot.resize(4);
    xdot[0] = x[2];
    xdot[1] = x[3];
    xdot[2] = u[0] - S(drag_) * x[2];
    xdot[3] = u[1] - S(drag_) * x[3];
  }

 private:
  double drag_;
  std::vector<core::VariableInfo> states_{{"px", "m", false}, {"py", "m", false}, {"vx", "m/s", false}, {"vy", "m/s", false}};
  std::vector<core::VariableInfo> inputs_{{"ax", "m/s^2", false}, {"ay", "m/s^2", false}};
};

void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

TEST(AnyModel, MissionOnAModelDefinedOnlyInTheTest) {
  core::ModelSpec spec;
  spec.name = "test_point_mass";
  spec.description = "planar point mass with drag";
  spec.parameters = {{"drag", core::ParameterSpec::Kind::kReal, 0.5, 0.0, 10.0, false, "1/s", "linear drag"}};
  spec.make = [](const std::map<std::string, double>& p) {
    return std::unique_ptr<core::ContinuousModel>(std::make_unique<PointMass>(p.at("drag")));
  };
  core::registerModel(spec);

  const auto dir = std::filesystem::temp_directory_path() / ("tubewalk_any_model_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write(dir / "problem.yaml", R"(name: point_mass
model: {name: test_point_mass, parameters: {drag: 0.5}}
sample_time: 0.1
partition:
  coordinate: vx
  cells: 2
  range: [-1.0, 1.0]
  edges: {rate_bound: 5.0}
bounds:
  state_error: {px: 0.2, py: 0.2, vx: 0.2, vy: 0.2}
  input_limits: {ax: [-1.0, 1.0], ay: [-1.0, 1.0]}
  disturbance: {px: 1.0e-3, py: 1.0e-3, vx: 1.0e-3, vy: 1.0e-3}
weights:
  L: [1, 1, 1, 1]
  R: [1, 1]
mpc: {horizon: 5}
)");
  write(dir / "mission.yaml", R"(name: point_mass_hop
problem: problem.yaml
workspace: [px, py]
start: {px: 0.0, py: 0.0}
goal: {px: 0.6, py: -0.3}
duration: {min: 4.0, max: 10.0}
state_bounds: {vx: [-0.4, 0.4], vy: [-0.4, 0.4]}
planner: {type: none}
optimizer: {iterations: 200, seconds: 20}
)");
  const planning::Mission m = planning::loadMission((dir / "mission.yaml").string());
  EXPECT_EQ(m.position_x, 0);
  EXPECT_EQ(m.position_z, 1);
  const auto design = design::designProblem(m.problem);
  ASSERT_TRUE(design.certified()) << design::summarizeDesign(design);
  EXPECT_TRUE(design.artifact.sets.certified) << design.artifact.sets.message;
  EXPECT_EQ(design.artifact.model, "test_point_mass");
  const planning::PlanResult plan = planning::planMission(m, &design.artifact);
  ASSERT_EQ(plan.status, planning::PlanStatus::kOk) << plan.message;

  runtime::TubeMpc mpc(runtime::Scheduler(design.artifact, plan.reference));
  runtime::PlantOptions po;
  po.input_limits = design.artifact.sets.input_limits;
  runtime::Plant plant(runtime::plantModel(design.artifact), m.problem.discretization.sample_time, po);
  runtime::SimulationOptions so;
  so.extra_samples = 20;
  const runtime::SimulationLog log = runtime::simulate(mpc, plant, so);
  const runtime::SimulationSummary sum = runtime::summarize(log, design.artifact.angle_states);
  EXPECT_EQ(sum.fallback, 0);
  EXPECT_EQ(sum.invalid, 0);
  EXPECT_LT(std::abs(log.x.back()[0] - 0.6), 1e-2);
  EXPECT_LT(std::abs(log.x.back()[1] + 0.3), 1e-2);
  std::filesystem::remove_all(dir);
}

TEST(AnyModel, MissionWithoutWorkspaceOnANonDroneModelSaysWhatToWrite) {
  // The pendulum has no x, z: the mission must name its position-like states.
  const auto dir = std::filesystem::temp_directory_path() / ("tubewalk_any_model_ws_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write(dir / "problem.yaml", R"(name: pend
model: {name: pendulum}
sample_time: 0.05
partition: {coordinate: phi, cells: 8, edges: {rate_bound: 3.0}}
bounds:
  state_error: {phi: 0.1, phi_dot: 0.3}
  input_limits: {tau: [-15.0, 15.0]}
weights: {L: [1, 1], R: [1]}
)");
  write(dir / "mission.yaml", "problem: problem.yaml\nstart: {phi: 0.0}\ngoal: {phi: 1.0}\nduration: {min: 2.0}\n");
  try {
    (void)planning::loadMission((dir / "mission.yaml").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("workspace: [phi, phi_dot]"), std::string::npos) << e.what();
  }
  write(dir / "mission.yaml",
        "problem: problem.yaml\nworkspace: [phi, phi_dot]\nstart: {phi: 0.0}\ngoal: {phi: 1.0, phi_dot: 0.5}\n"
        "duration: {min: 2.0}\n");
  try {
    (void)planning::loadMission((dir / "mission.yaml").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("equation phi: dphi/dt = 0.5 rad/s != 0"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tubewalk
