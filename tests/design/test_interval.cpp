// Interval arithmetic: enclosures of random point evaluations, outward rounding, derivatives.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/interval.hpp"
#include "tubewalk/core/jacobian_parametrization.hpp"

namespace tubewalk::core {
namespace {

TEST(Interval, EnclosesPointEvaluations) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 4.0), w(0.0, 2.0);
  for (int t = 0; t < 2000; ++t) {
    const double a0 = u(rng), b0 = u(rng);
    const Interval a(a0, a0 + w(rng)), b(b0, b0 + w(rng));
    std::uniform_real_distribution<double> pa(a.lo, a.hi), pb(b.lo, b.hi);
    for (int s = 0; s < 10; ++s) {
      const double x = pa(rng), y = pb(rng);
      EXPECT_TRUE((a + b).contains(x + y));
      EXPECT_TRUE((a - b).contains(x - y));
      EXPECT_TRUE((a * b).contains(x * y));
      EXPECT_TRUE(sin(a).contains(std::sin(x)));
      EXPECT_TRUE(cos(a).contains(std::cos(x)));
      EXPECT_TRUE(sqr(a).contains(x * x));
      if (!b.contains(0.0)) {
        EXPECT_TRUE((a / b).contains(x / y));
      }
    }
  }
}

TEST(Interval, RoundsOutward) {
  const Interval third = Interval(1.0) / Interval(3.0);
  EXPECT_LT(third.lo, third.hi);
  EXPECT_LE(third.lo * 3.0, 1.0);
  const Interval s = Interval(0.1) + Interval(0.2);
  EXPECT_TRUE(s.contains(0.30000000000000004));
  EXPECT_LT(s.lo, 0.30000000000000004);
  EXPECT_LE(s.lo, 0.3);
  // Extremes inside the interval.
  EXPECT_EQ(sin(Interval(1.0, 2.0)).hi, 1.0);
  EXPECT_EQ(cos(Interval(3.0, 3.5)).lo, -1.0);
  EXPECT_EQ((Interval(1.0) / Interval(-1.0, 1.0)).hi, std::numeric_limits<double>::infinity());
}

TEST(IntervalDual, DerivativeEnclosesPointDerivatives) {
  // f(x, y) = sin(x) y + x² / (1 + y²)
  std::mt19937 rng(5);
  const Interval X(0.2, 0.9), Y(-0.5, 0.4);
  const IntervalDual x(X, 2, 0), y(Y, 2, 1);
  const IntervalDual f = sin(x) * y + x * x / (IntervalDual(1.0) + y * y);
  std::uniform_real_distribution<double> px(X.lo, X.hi), py(Y.lo, Y.hi);
  for (int s = 0; s < 1000; ++s) {
    const double a = px(rng), b = py(rng);
    const double dfdx = std::cos(a) * b + 2 * a / (1 + b * b);
    const double dfdy = std::sin(a) - a * a * 2 * b / ((1 + b * b) * (1 + b * b));
    EXPECT_TRUE(f.v.contains(std::sin(a) * b + a * a / (1 + b * b)));
    EXPECT_TRUE(f.d[0].contains(dfdx));
    EXPECT_TRUE(f.d[1].contains(dfdy));
  }
}

TEST(Geometry, ArcPolygonContainsArcAndIsSmallerThanTheBox) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-7.0, 7.0), w(0.01, 3.0);
  for (int t = 0; t < 300; ++t) {
    const double a = u(rng), b = a + w(rng);
    const auto poly = geometry::arcPolygon(a, b, std::numbers::pi / 6);
    std::uniform_real_distribution<double> pt(a, b);
    for (int s = 0; s < 200; ++s) {
      const double th = pt(rng);
      EXPECT_LE(geometry::polygonViolation(poly, {std::cos(th), std::sin(th)}), 0.0) << a << " " << b << " " << th;
    }
    for (double th : {a, b}) EXPECT_LE(geometry::polygonViolation(poly, {std::cos(th), std::sin(th)}), 0.0);
  }
  // Tighter than the interval box of (cos, sin) over cell 1 of the ring ⊕ 0.1 rad.
  const double a1 = 0.29, b1 = 1.28;
  const Interval th(a1, b1);
  const Interval c = cos(th), s = sin(th);
  EXPECT_LT(geometry::hullArea(geometry::arcPolygon(a1, b1, std::numbers::pi / 6)), 0.5 * c.width() * s.width());
  // A point just outside the arc's hull (beyond the tangent at the middle) is rejected.
  const auto poly = geometry::arcPolygon(0.0, 0.5, std::numbers::pi / 6);
  EXPECT_GT(geometry::polygonViolation(poly, {1.05 * std::cos(0.25), 1.05 * std::sin(0.25)}), 0.0);
}

TEST(Geometry, DiskBoxPolygonContainsRotatedVelocities) {
  CrazyflieLongitudinal model;
  const auto par = model.affineJacobian();
  ASSERT_TRUE(par.has_value());
  std::mt19937 rng(13);
  Box xs(VectorXd::Constant(6, -1.0), VectorXd::Constant(6, 1.0));
  xs.lower[2] = 0.29;
  xs.upper[2] = 1.28;
  xs.lower[3] = -0.5;
  xs.upper[3] = 0.3;
  xs.lower[4] = -0.2;
  xs.upper[4] = 0.4;
  const Box us(VectorXd::Constant(2, -1.0), VectorXd::Constant(2, 1.0));
  const auto groups = par->enclose(xs, us, ParameterEnclosureOptions{});
  ASSERT_EQ(groups.size(), 2u);
  std::vector<Eigen::Vector2d> g0, g1;
  for (const auto& v : groups[0].vertices) g0.emplace_back(v[0], v[1]);
  for (const auto& v : groups[1].vertices) g1.emplace_back(v[0], v[1]);
  for (int s = 0; s < 5000; ++s) {
    VectorXd x(6);
    for (int i = 0; i < 6; ++i) x[i] = std::uniform_real_distribution<double>(xs.lower[i], xs.upper[i])(rng);
    const VectorXd th = par->evaluate(x, VectorXd::Zero(2));
    EXPECT_LE(geometry::polygonViolation(g0, {th[0], th[1]}), 0.0);
    EXPECT_LE(geometry::polygonViolation(g1, {th[2], th[3]}), 0.0);
  }
}

}  // namespace
}  // namespace tubewalk::core
