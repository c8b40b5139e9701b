// Models written in YAML (docs/model-format.md): the YAML drone equals the compiled one in
// values, exact Jacobians and interval enclosures, and a design on it reproduces the compiled
// drone's certificate margin; errors name file, line and column; the registry is open.
#include <gtest/gtest.h>

#include <fstream>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/expression_model.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/core/pendulum.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/design/jacobian_polytope.hpp"
#include "tubewalk/graph/model_file.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk {
namespace {

std::string source(const std::string& rel) { return std::string(TUBEWALK_SOURCE_DIR) + "/" + rel; }

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::shared_ptr<const core::ContinuousModel> yamlModel(const std::string& rel) {
  return std::make_shared<core::ExpressionModel>(graph::loadModelFile(source(rel)));
}

TEST(YamlModel, DroneEqualsCompiledValuesJacobiansEnclosures) {
  const auto yaml = yamlModel("examples/models/crazyflie.yaml");
  const core::CrazyflieLongitudinal compiled;
  ASSERT_EQ(yaml->stateNames(), compiled.stateNames());
  ASSERT_EQ(yaml->inputNames(), compiled.inputNames());
  ASSERT_EQ(yaml->angleMask(), compiled.angleMask());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> big(-4.0, 4.0), w(0.0, 0.5);
  for (int t = 0; t < 500; ++t) {
    VectorXd x(6), u(2);
    for (int i = 0; i < 6; ++i) x[i] = big(rng);
    for (int i = 0; i < 2; ++i) u[i] = big(rng);
    VectorXd fy(6), fc(6);
    yaml->rhs(x, u, fy);
    compiled.rhs(x, u, fc);
    EXPECT_EQ(fy, fc);  // the same operations in the same order: bitwise equal
    MatrixXd Ay, By, Ac, Bc;
    yaml->jacobians(x, u, Ay, By);
    compiled.jacobians(x, u, Ac, Bc);
    EXPECT_EQ(Ay, Ac);
    EXPECT_EQ(By, Bc);
    // Interval and interval-derivative enclosures over a random box around (x, u).
    VectorX<core::Interval> xi(6), ui(2), gi, ci;
    VectorX<core::IntervalDual> xd(6), ud(2), gd, cd;
    for (int i = 0; i < 6; ++i) {
      xi[i] = core::Interval(x[i], x[i] + w(rng));
      xd[i] = core::IntervalDual(xi[i], 8, i);
    }
    for (int i = 0; i < 2; ++i) {
      ui[i] = core::Interval(u[i], u[i] + w(rng));
      ud[i] = core::IntervalDual(ui[i], 8, 6 + i);
    }
    yaml->rhs(xi, ui, gi);
    compiled.rhs(xi, ui, ci);
    yaml->rhs(xd, ud, gd);
    compiled.rhs(xd, ud, cd);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(gi[i], ci[i]) << i;
      EXPECT_EQ(gd[i], cd[i]) << i;
      EXPECT_TRUE(gi[i].contains(fy[i])) << i;
    }
  }
  // The discrete interval enclosure used by the design (Euler and RK4 with sub-steps).
  for (auto method : {core::DiscretizationMethod::kEuler, core::DiscretizationMethod::kRk4}) {
    core::Discretization disc;
    disc.method = method;
    disc.substeps = method == core::DiscretizationMethod::kRk4 ? 2 : 1;
    disc.sample_time = 0.04;
    const core::DiscreteModel dy(yaml, disc);
    const core::DiscreteModel dc(std::make_shared<core::CrazyflieLongitudinal>(), disc);
    VectorXd lo(6), hi(6);
    lo << -0.3, -0.2, -0.5, -0.1, -0.1, -0.2;
    hi << 0.3, 0.2, 0.4, 0.1, 0.1, 0.2;
    const core::Box xs(lo, hi), us(Eigen::Vector2d(0.2, -3.0), Eigen::Vector2d(0.5, 3.0));
    const auto ey = design::intervalEnclosure(dy, xs, us, false);
    const auto ec = design::intervalEnclosure(dc, xs, us, false);
    EXPECT_EQ(ey.A_lower, ec.A_lower);
    EXPECT_EQ(ey.A_upper, ec.A_upper);
    EXPECT_EQ(ey.B_lower, ec.B_lower);
    EXPECT_EQ(ey.B_upper, ec.B_upper);
  }
  // Steady state: given expressions (hover) and the at-rest check.
  VectorXd hover = VectorXd::Zero(6);
  const auto uy = yaml->steadyStateInput(hover);
  ASSERT_TRUE(uy.has_value());
  EXPECT_EQ(*uy, *compiled.steadyStateInput(hover));
  hover[3] = 0.1;  // moving forward: not at rest
  EXPECT_FALSE(yaml->steadyStateInput(hover).has_value());
  EXPECT_NE(core::steadyStateFailure(*yaml, hover).find("equation x:"), std::string::npos)
      << core::steadyStateFailure(*yaml, hover);
}

TEST(YamlModel, PendulumNewtonSteadyStateAndEnclosuresContainPoints) {
  const auto yaml = yamlModel("examples/models/pendulum.yaml");
  const core::Pendulum compiled;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> big(-3.0, 3.0);
  for (int t = 0; t < 200; ++t) {
    VectorXd x(2), u(1);
    x << big(rng), big(rng);
    u << big(rng);
    VectorXd fy(2), fc(2);
    yaml->rhs(x, u, fy);
    compiled.rhs(x, u, fc);
    EXPECT_NEAR((fy - fc).lpNorm<Eigen::Infinity>(), 0.0, 1e-14);
    MatrixXd Ay, By, Ac, Bc;
    yaml->jacobians(x, u, Ay, By);
    compiled.jacobians(x, u, Ac, Bc);
    EXPECT_NEAR((Ay - Ac).lpNorm<Eigen::Infinity>(), 0.0, 1e-14);
    EXPECT_NEAR((By - Bc).lpNorm<Eigen::Infinity>(), 0.0, 1e-14);
    // Newton's steady-state torque equals m g l sin(phi).
    VectorXd rest(2);
    rest << x[0], 0.0;
    const auto ss = yaml->steadyStateInput(rest);
    ASSERT_TRUE(ss.has_value());
    EXPECT_NEAR((*ss)[0], (*compiled.steadyStateInput(rest))[0], 1e-10);
  }
  VectorXd spinning(2);
  spinning << 0.3, 1.0;
  EXPECT_NE(core::steadyStateFailure(*yaml, spinning).find("equation phi: dphi/dt = 1 rad/s"), std::string::npos)
      << core::steadyStateFailure(*yaml, spinning);
}

TEST(YamlModel, AllFunctionsEnclosePointValuesAndDerivatives) {
  core::ModelDefinition d;
  d.name = "all_functions";
  d.states = {{"a", "", false}, {"b", "", false}};
  d.inputs = {{"u", "", false}};
  d.parameters = {{"k", 2.0, "", ""}};
  d.equations = {{"sin(a)*cos(b) + tan(a/4) + exp(b/3) - log(2 + a) + sqrt(3 + b)", "", 0, 0, "e.a"},
                 {"abs(a - b)^3 + min(a, u) * max(b, u) - a^-2 + (2 + b)^(1/k) + pow(3 + a, b) + pi", "", 0, 0, "e.b"}};
  const core::ExpressionModel m(d);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> s(-1.0, 1.0), w(0.0, 0.3);
  for (int t = 0; t < 300; ++t) {
    const double a0 = 0.5 + 0.4 * s(rng), b0 = s(rng), u0 = s(rng);
    VectorX<core::IntervalDual> xd(2), ud(1), fd;
    xd[0] = core::IntervalDual(core::Interval(a0, a0 + w(rng)), 3, 0);
    xd[1] = core::IntervalDual(core::Interval(b0, b0 + w(rng)), 3, 1);
    ud[0] = core::IntervalDual(core::Interval(u0, u0 + w(rng)), 3, 2);
    m.rhs(xd, ud, fd);
    for (int k = 0; k < 20; ++k) {
      VectorXd x(2), u(1);
      x << xd[0].v.lo + (xd[0].v.hi - xd[0].v.lo) * (0.5 + 0.5 * s(rng)),
          xd[1].v.lo + (xd[1].v.hi - xd[1].v.lo) * (0.5 + 0.5 * s(rng));
      u << ud[0].v.lo + (ud[0].v.hi - ud[0].v.lo) * (0.5 + 0.5 * s(rng));
      VectorXd f(2);
      m.rhs(x, u, f);
      MatrixXd A, B;
      m.jacobians(x, u, A, B);
      for (int i = 0; i < 2; ++i) {
        EXPECT_TRUE(fd[i].v.contains(f[i])) << i << " " << fd[i].v << " " << f[i];
        for (int j = 0; j < 2; ++j) EXPECT_TRUE(fd[i].d[static_cast<std::size_t>(j)].contains(A(i, j))) << i << j;
        EXPECT_TRUE(fd[i].d[2].contains(B(i, 0))) << i;
      }
      // Exact derivatives: AutoDiff against central differences.
      const double h = 1e-6;
      for (int j = 0; j < 2; ++j) {
        VectorXd xp = x, xm = x, fp(2), fm(2);
        xp[j] += h;
        xm[j] -= h;
        m.rhs(xp, u, fp);
        m.rhs(xm, u, fm);
        EXPECT_NEAR(A(0, j), (fp[0] - fm[0]) / (2 * h), 1e-6);
        EXPECT_NEAR(A(1, j), (fp[1] - fm[1]) / (2 * h), 1e-5);
      }
    }
  }
}

std::string errorOf(const std::string& text) {
  try {
    (void)graph::parseModelText(text, "m.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(YamlModel, ErrorsNameFileLineAndColumn) {
  const std::string head = "model:\n  name: bad\n  states: [x, y]\n  inputs: [u]\n  parameters: {k: 0}\n  equations:\n";
  EXPECT_EQ(errorOf(head + "    x: u/k + y\n    y: x\n"),
            "m.yaml:7: model.equations.x: u/k + y: division by a constant 0 (column 9)");
  EXPECT_EQ(errorOf(head + "    x: u + 2*sn(y)\n    y: x\n"),
            "m.yaml:7: model.equations.x: u + 2*sn(y): unknown function 'sn'; known: sin, cos, tan, exp, log, sqrt, "
            "abs, min, max, pow (column 14)");
  EXPECT_EQ(errorOf(head + "    x: \"u + q\"\n    y: x\n"), "m.yaml:7: model.equations.x: u + q: unknown symbol 'q' (column 13)");
  EXPECT_EQ(errorOf(head + "    x: (u + y\n    y: x\n"),
            "m.yaml:7: model.equations.x: (u + y: missing ')' for the '(' at column 1 (column 14)");
  EXPECT_EQ(errorOf(head + "    x: min(u)\n    y: x\n"), "m.yaml:7: model.equations.x: min(u): min takes 2 arguments, got 1 (column 8)");
  EXPECT_EQ(errorOf(head + "    x: u * * y\n    y: x\n"), "m.yaml:7: model.equations.x: u * * y: unexpected '*' (column 12)");
  EXPECT_EQ(errorOf(head + "    x: u\n"), "m.yaml:7: model.equations: (mapping): no equation for state y");
  EXPECT_EQ(errorOf(head + "    x: u\n    y: x\n    w: 1\n"),
            "m.yaml:9: model.equations.w: 1: unknown state; the states are: x, y");
  EXPECT_EQ(errorOf(head + "    x: sqrt(k - 1)\n    y: x\n"),
            "m.yaml:7: model.equations.x: sqrt(k - 1): sqrt of the constant -1 (must be >= 0) (column 8)");
  EXPECT_EQ(errorOf("model:\n  name: bad\n  states: [x, sin]\n  equations: {x: 1, sin: 2}\n"),
            "m.yaml:2: model.states: sin: is reserved (a function or constant name)");
  EXPECT_EQ(errorOf("model:\n  name: bad\n  states: [x]\n  inputs: [u]\n  equations: {x: u}\n  steady_state: {u: u}\n"),
            "m.yaml:6: model.steady_state.u: u: an input (u) cannot appear in a steady-state expression; use states and parameters");
  EXPECT_EQ(errorOf("model:\n  name: bad\n  states: [x]\n  equations: {x: 1}\n  colour: red\n"),
            "m.yaml:5: model.colour: red: unknown key; allowed keys of model: name, description, states, inputs, "
            "parameters, equations, steady_state");
}

// A model defined only here, in C++: registered, then found by every by-name path.
class Integrator final : public core::ModelBase<Integrator> {
 public:
  [[nodiscard]] std::string name() const override { return "test_double_integrator"; }
  [[nodiscard]] const std::vector<core::VariableInfo>& states() const override { return states_; }
  [[nodiscard]] const std::vector<core::VariableInfo>& inputs() const override { return inputs_; }
  [[nodiscard]] std::map<std::string, double> parameters() const override { return {}; }
  template <class S>
  void dynamics(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const {
    xdot.resize(2);
    xdot[0] = x[1];
    xdot[1] = u[0];
  }

 private:
  std::vector<core::VariableInfo> states_{{"p", "m", false}, {"v", "m/s", false}};
  std::vector<core::VariableInfo> inputs_{{"a", "m/s^2", false}};
};

TEST(ModelRegistry, OpenForCppAndYamlModels) {
  core::ModelSpec s;
  s.name = "test_double_integrator";
  s.make = [](const std::map<std::string, double>&) { return std::unique_ptr<core::ContinuousModel>(new Integrator()); };
  core::registerModel(s);
  EXPECT_EQ(core::makeModel("test_double_integrator", {})->stateDim(), 2);
  EXPECT_THROW(core::registerModel(s), InputError);  // a taken name
  s.name = "crazyflie_longitudinal";
  EXPECT_THROW(core::registerModel(s), InputError);
  // YAML: the same definition again is a no-op, another one under the same name is refused.
  core::ModelDefinition d = graph::loadModelFile(source("examples/models/pendulum.yaml"));
  core::registerModelDefinition(d);
  core::registerModelDefinition(d);
  EXPECT_EQ(core::makeModel("pendulum_yaml", {{"length", 2.0}})->parameters().at("length"), 2.0);
  d.equations[1].text = "tau";
  EXPECT_THROW(core::registerModelDefinition(d), InputError);
}

// A problem text with the model section replaced and the interval enclosure forced.
std::string forwardProblemWith(const std::string& model_section) {
  std::string t = readFile(source("examples/problems/crazyflie_forward.yaml"));
  const auto a = t.find("model:\n");
  const auto b = t.find("sample_time:");
  t = t.substr(0, a) + model_section + t.substr(b);
  // One node keeps the test short (256 interval vertices per node, two designs).
  const auto u = t.find("use: [7, 0, 1]");
  t.replace(u, 14, "use: [0]");
  return t + "design: {enclosure: interval, sample_check: 200, diagnose: false}\n";
}

TEST(YamlModel, DesignReproducesTheCompiledDronesMargin) {
  const std::string compiled_text =
      forwardProblemWith("model:\n  name: crazyflie_longitudinal\n  parameters: {mass: 0.034, gravity: 9.81}\n");
  const std::string yaml_text = forwardProblemWith("model: {file: models/crazyflie.yaml}\n");
  const auto pc = graph::parseProblem(compiled_text, source("examples/forward_compiled.yaml"));
  const auto py = graph::parseProblem(yaml_text, source("examples/forward_yaml.yaml"));
  EXPECT_EQ(py.model->name(), "crazyflie_yaml");
  design::DesignRunOptions o;
  o.compute_sets = false;
  const auto rc = design::designProblem(pc, o);
  const auto ry = design::designProblem(py, o);
  EXPECT_EQ(rc.artifact.feasible, ry.artifact.feasible);
  EXPECT_NEAR(rc.artifact.certificate.worst_margin, ry.artifact.certificate.worst_margin, 1e-9)
      << rc.artifact.certificate.worst_margin << " vs " << ry.artifact.certificate.worst_margin;
  std::cout << std::setprecision(17) << "certificate margin: compiled " << rc.artifact.certificate.worst_margin << ", YAML "
            << ry.artifact.certificate.worst_margin << "\n";
  // The artifact embeds the definition; a reader rebuilds the same model from the JSON alone.
  ASSERT_TRUE(ry.artifact.model_definition != nullptr);
  const core::DesignArtifact back = core::designFromJson(core::toJson(ry.artifact));
  ASSERT_TRUE(back.model_definition != nullptr);
  EXPECT_EQ(back.model_definition->fingerprint(), ry.artifact.model_definition->fingerprint());
  const core::ExpressionModel rebuilt(*back.model_definition);
  VectorXd x = VectorXd::LinSpaced(6, -0.5, 0.5), u(2), f1(6), f2(6);
  u << 0.3, 1.0;
  rebuilt.rhs(x, u, f1);
  py.model->rhs(x, u, f2);
  EXPECT_EQ(f1, f2);
}

}  // namespace
}  // namespace tubewalk
