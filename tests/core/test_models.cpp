#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "matrix_compare.hpp"
#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"

namespace tubewalk::core {
namespace {

using test::matricesNear;

struct Case {
  std::string model;
  std::map<std::string, double> params;
  DiscretizationMethod method;
  int substeps;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.model << "/" << toString(c.method) << "/" << c.substeps << (c.params.empty() ? "" : "/coriolis");
}

std::vector<Case> allCases() {
  std::vector<Case> v;
  for (const auto& spec : modelRegistry()) {
    std::vector<std::map<std::string, double>> variants{{}};
    if (spec.name == "crazyflie_longitudinal") variants.push_back({{"coriolis", 1.0}});
    for (const auto& p : variants)
      for (auto m : {DiscretizationMethod::kEuler, DiscretizationMethod::kRk4})
        for (int s : {1, 3}) v.push_back({spec.name, p, m, s});
  }
  return v;
}

class DiscreteJacobian : public ::testing::TestWithParam<Case> {};

// Jacobians of the discrete map by AutoDiff against central differences at random points.
TEST_P(DiscreteJacobian, MatchesCentralDifferences) {
  const Case& c = GetParam();
  std::shared_ptr<const ContinuousModel> model = makeModel(c.model, c.params);
  DiscreteModel dm(model, {c.method, c.substeps, 0.04});
  const int n = dm.stateDim();
  const int m = dm.inputDim();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    VectorXd x(n), u(m);
    for (int i = 0; i < n; ++i) x[i] = U(rng);
    for (int i = 0; i < m; ++i) u[i] = U(rng);
    MatrixXd A, B;
    dm.jacobians(x, u, A, B);
    const double h = 1e-6;
    MatrixXd Afd(n, n), Bfd(n, m);
    for (int j = 0; j < n; ++j) {
      VectorXd xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      Afd.col(j) = (dm.step(xp, u) - dm.step(xm, u)) / (2 * h);
    }
    for (int j = 0; j < m; ++j) {
      VectorXd up = u, um = u;
      up[j] += h;
      um[j] -= h;
      Bfd.col(j) = (dm.step(x, up) - dm.step(x, um)) / (2 * h);
    }
    EXPECT_TRUE(matricesNear(A, Afd, 1e-7, 1e-7)) << c.model << " trial " << trial;
    EXPECT_TRUE(matricesNear(B, Bfd, 1e-7, 1e-7)) << c.model << " trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryModelAndDiscretization, DiscreteJacobian, ::testing::ValuesIn(allCases()),
                         [](const auto& param_info) {
                           const Case& c = param_info.param;
                           std::string s = c.model + "_" + toString(c.method) + "_s" + std::to_string(c.substeps);
                           if (!c.params.empty()) s += "_coriolis";
                           return s;
                         });

TEST(Crazyflie, HoverIsAnEquilibrium) {
  for (bool coriolis : {false, true}) {
    CrazyflieLongitudinal cf({0.034, 9.81, coriolis});
    VectorXd x = VectorXd::Zero(6);
    x[CrazyflieLongitudinal::kX] = 0.7;  // any forward position
    auto u = cf.steadyStateInput(x);
    ASSERT_TRUE(u.has_value());
    EXPECT_NEAR((*u)[0], 0.034 * 9.81, 1e-15);
    VectorXd xdot(6);
    cf.rhs(x, *u, xdot);
    EXPECT_LT(xdot.norm(), 1e-14) << xdot.transpose();
    // Discrete maps keep it too.
    for (auto method : {DiscretizationMethod::kEuler, DiscretizationMethod::kRk4}) {
      DiscreteModel dm(std::make_shared<CrazyflieLongitudinal>(cf), {method, 2, 0.04});
      EXPECT_LT((dm.step(x, *u) - x).norm(), 1e-14);
    }
  }
  // The paper's printed v̇_f = T/m + g sin θ would accelerate at rest: ours does not.
  CrazyflieLongitudinal cf;
  VectorXd x = VectorXd::Zero(6), u(2), xdot(6);
  u << cf.hoverThrust(), 0.0;
  cf.rhs(x, u, xdot);
  EXPECT_EQ(xdot[CrazyflieLongitudinal::kVf], 0.0);
  // Tilted at rest there is no equilibrium.
  x[CrazyflieLongitudinal::kTheta] = 0.2;
  EXPECT_FALSE(cf.steadyStateInput(x).has_value());
}

TEST(Crazyflie, CoriolisTermsOnlyWithOption) {
  VectorXd x(6), u(2), f0(6), f1(6);
  x << 0, 0, 0.1, 0.3, -0.2, 0;
  u << 0.3, 1.5;
  CrazyflieLongitudinal({0.034, 9.81, false}).rhs(x, u, f0);
  CrazyflieLongitudinal({0.034, 9.81, true}).rhs(x, u, f1);
  EXPECT_NEAR(f1[3] - f0[3], -1.5 * -0.2, 1e-14);
  EXPECT_NEAR(f1[4] - f0[4], 1.5 * 0.3, 1e-14);
  EXPECT_EQ((f1 - f0).head(3).norm(), 0.0);
}

// Global error of RK4 over a fixed horizon shrinks like h^4, Euler like h.
TEST(Discretization, ConvergenceOrders) {
  auto model = std::shared_ptr<const ContinuousModel>(makeModel("crazyflie_longitudinal", {{"coriolis", 1.0}}));
  VectorXd x0(6), u(2);
  x0 << 0, 0, 0.3, 0.5, -0.2, 0;
  u << 0.31, 0.8;
  auto integrate = [&](DiscretizationMethod meth, int substeps) {
    DiscreteModel dm(model, {meth, substeps, 0.2});
    return dm.step(x0, u);
  };
  const VectorXd ref = integrate(DiscretizationMethod::kRk4, 512);
  auto order = [&](DiscretizationMethod meth) {
    const double e1 = (integrate(meth, 4) - ref).norm();
    const double e2 = (integrate(meth, 8) - ref).norm();
    return std::log2(e1 / e2);
  };
  EXPECT_NEAR(order(DiscretizationMethod::kRk4), 4.0, 0.25);
  EXPECT_NEAR(order(DiscretizationMethod::kEuler), 1.0, 0.2);
}

TEST(Discretization, FloatMatchesDouble) {
  auto model = std::shared_ptr<const ContinuousModel>(makeModel("crazyflie_longitudinal", {}));
  DiscreteModel dm(model, {DiscretizationMethod::kRk4, 2, 0.04});
  VectorXd x(6), u(2);
  x << 0.1, -0.2, 0.05, 0.3, 0.1, 0.01;
  u << 0.35, -0.4;
  VectorX<float> xf = x.cast<float>(), uf = u.cast<float>(), out(6);
  dm.step<float>(xf, uf, out);
  EXPECT_TRUE(matricesNear(out.cast<double>(), dm.step(x, u), 1e-5));
}

TEST(Discretization, RejectsBadOptions) {
  EXPECT_THROW(Discretization({DiscretizationMethod::kEuler, 0, 0.04}).validate(), InputError);
  EXPECT_THROW(Discretization({DiscretizationMethod::kEuler, 1, -1.0}).validate(), InputError);
  EXPECT_THROW((void)parseDiscretizationMethod("rk45"), InputError);
}

TEST(Angles, WrapIntoHalfOpenInterval) {
  const double pi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(wrapAngle(pi), pi);
  EXPECT_DOUBLE_EQ(wrapAngle(-pi), pi);
  EXPECT_NEAR(wrapAngle(3 * pi / 2), -pi / 2, 1e-15);
  EXPECT_NEAR(wrapAngle(-7.0), -7.0 + 2 * pi, 1e-15);
  EXPECT_NEAR(wrapAngle(0.3), 0.3, 0.0);
  for (double a = -20; a < 20; a += 0.37) {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -pi);
    EXPECT_LE(w, pi);
    EXPECT_NEAR(std::remainder(w - a, 2 * pi), 0.0, 1e-12);
  }
  VectorXd x(2), r(2), e(2);
  x << 3.1, 3.1;
  r << -3.1, -3.1;
  wrappedError<double>(x, r, {true, false}, e);
  EXPECT_NEAR(e[0], 6.2 - 2 * pi, 1e-12);
  EXPECT_NEAR(e[1], 6.2, 1e-12);
}

TEST(Registry, ValidatesParameters) {
  EXPECT_THROW((void)makeModel("quadrotor3d", {}), InputError);
  try {
    (void)makeModel("crazyflie_longitudinal", {{"mass", -1.0}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "model.parameters.mass");
    EXPECT_EQ(e.rule(), "must be > 0");
  }
  EXPECT_THROW((void)makeModel("crazyflie_longitudinal", {{"coriolis", 0.5}}), InputError);
  EXPECT_THROW((void)makeModel("crazyflie_longitudinal", {{"drag", 0.5}}), InputError);
  auto m = makeModel("crazyflie_longitudinal", {{"mass", 0.03}});
  EXPECT_DOUBLE_EQ(m->parameters().at("mass"), 0.03);
  EXPECT_EQ(m->stateNames().size(), 6u);
  EXPECT_EQ(m->angleMask()[2], true);
}

TEST(InputErrorFormat, OneLine) {
  InputError e("partition.cells", "0", "must be >= 1", "problem.yaml", 12);
  EXPECT_STREQ(e.what(), "problem.yaml:12: partition.cells: 0: must be >= 1");
  EXPECT_STREQ(InputError("a", "b", "c").within("x").what(), "x.a: b: c");
}

}  // namespace
}  // namespace tubewalk::core
