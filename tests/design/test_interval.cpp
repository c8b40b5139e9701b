// Interval arithmetic: enclosures of random point evaluations, outward rounding, derivatives.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/discretization.hpp"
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

TEST(IntervalHessian, SecondDerivativesEnclosePointSecondDerivatives) {
  // f(x, y) = sin(x) y + x² / (1 + y²) + exp(x y) + sqrt(1 + x) tan(y) + log(2 + y) x³ (every
  // function of the type). Analytic second derivatives at random points must lie in the enclosures.
  std::mt19937 rng(6);
  const Interval X(0.2, 0.9), Y(-0.5, 0.4);
  const IntervalHessian x(X, 2, 0), y(Y, 2, 1);
  const IntervalHessian one(1.0), two(2.0);
  const IntervalHessian f = sin(x) * y + x * x / (one + y * y) + exp(x * y) + sqrt(one + x) * tan(y) +
                            log(two + y) * pow(x, 3);
  std::uniform_real_distribution<double> px(X.lo, X.hi), py(Y.lo, Y.hi);
  for (int s = 0; s < 1000; ++s) {
    const double a = px(rng), b = py(rng);
    const double q = 1 + b * b, e = std::exp(a * b), r = std::sqrt(1 + a), t = std::tan(b), sec2 = 1 + t * t,
                 l = std::log(2 + b);
    const double fxx = -std::sin(a) * b + 2 / q + b * b * e - t / (4 * r * r * r) + 6 * a * l;
    const double fyy = a * a * (6 * b * b - 2) / (q * q * q) + a * a * e + r * 2 * t * sec2 - a * a * a / ((2 + b) * (2 + b));
    const double fxy = std::cos(a) - 4 * a * b / (q * q) + e * (1 + a * b) + sec2 / (2 * r) + 3 * a * a / (2 + b);
    EXPECT_TRUE(f.hess(0, 0).contains(fxx)) << a << " " << b;
    EXPECT_TRUE(f.hess(1, 1).contains(fyy)) << a << " " << b;
    EXPECT_TRUE(f.hess(0, 1).contains(fxy)) << a << " " << b;
    EXPECT_TRUE(f.hess(1, 0).contains(fxy)) << a << " " << b;
    EXPECT_TRUE(f.d[0].contains(std::cos(a) * b + 2 * a / q + b * e + t / (2 * r) + 3 * a * a * l));
  }
  // A kink on the box: no second derivative there, every entry (−∞, ∞); off the kink: exact sign.
  const IntervalHessian k = abs(x - IntervalHessian(0.5));
  EXPECT_TRUE(std::isinf(k.hess(0, 0).hi) && std::isinf(k.hess(0, 0).lo));
  const IntervalHessian k2 = abs(x - IntervalHessian(2.0));
  EXPECT_EQ(k2.hess(0, 0).lo, 0.0);
  EXPECT_EQ(k2.hess(0, 0).hi, 0.0);
}

TEST(IntervalHessian, RK4MapOfTheCrazyflieEnclosesFiniteDifferenceHessians) {
  // The discrete map the W bounds differentiate twice (RK4, 10 sub-steps): central differences of
  // the exact AutoDiff Jacobian at random points of a box must lie in the interval Hessian (up to
  // the O(h²) error of the difference, 1e-5 here); a box around a point gives a tight enclosure.
  const auto model = std::make_shared<CrazyflieLongitudinal>();
  const DiscreteModel f(model, Discretization{DiscretizationMethod::kRk4, 10, 0.04});
  const int n = f.stateDim(), m = f.inputDim(), q = n + m;
  const double lo_v[] = {-0.1, -0.1, 0.05, 0.2, -0.2, -0.1, 0.30, -0.8};
  const double hi_v[] = {0.1, 0.1, 0.25, 0.5, 0.2, 0.1, 0.36, 0.8};
  ASSERT_EQ(q, 8);
  const VectorXd lo = Eigen::Map<const VectorXd>(lo_v, q), hi = Eigen::Map<const VectorXd>(hi_v, q);
  VectorX<IntervalHessian> x(n), u(m), y(n);
  for (int i = 0; i < n; ++i) x[i] = IntervalHessian(Interval(lo[i], hi[i]), q, i);
  for (int i = 0; i < m; ++i) u[i] = IntervalHessian(Interval(lo[n + i], hi[n + i]), q, n + i);
  f.step(x, u, y);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> t(0.0, 1.0);
  auto jac = [&](const VectorXd& z) {
    MatrixXd A, B;
    f.jacobians(z.head(n), z.tail(m), A, B);
    MatrixXd J(n, q);
    J.leftCols(n) = A;
    J.rightCols(m) = B;
    return J;
  };
  const double h = 1e-5;
  int nonzero = 0;
  for (int s = 0; s < 50; ++s) {
    VectorXd z(q);
    for (int i = 0; i < q; ++i) z[i] = lo[i] + t(rng) * (hi[i] - lo[i]) * 0.98 + 0.01 * (hi[i] - lo[i]);
    for (int b = 0; b < q; ++b) {
      VectorXd zp = z, zm = z;
      zp[b] += h;
      zm[b] -= h;
      const MatrixXd d2 = (jac(zp) - jac(zm)) / (2 * h);  // column a: ∂²f/∂ξ_a∂ξ_b
      for (int r = 0; r < n; ++r)
        for (int a = 0; a < q; ++a) {
          const Interval e = y[r].hess(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
          EXPECT_GE(d2(r, a), e.lo - 1e-5) << r << " " << a << " " << b;
          EXPECT_LE(d2(r, a), e.hi + 1e-5) << r << " " << a << " " << b;
          if (std::abs(d2(r, a)) > 1e-4) ++nonzero;
        }
    }
  }
  EXPECT_GT(nonzero, 100);  // the map is curved: the check is not of zeros
}

// The reference definitions the fast paths of interval.cpp replace (decision 150): ends rounded
// by std::nextafter when the TwoSum/FMA error says the rounded result is not exact, and the
// product as the min/max of its four end products. The fast code must give the same ends.
namespace reference {
double down(double v) { return std::nextafter(v, -std::numeric_limits<double>::infinity()); }
double up(double v) { return std::nextafter(v, std::numeric_limits<double>::infinity()); }
double prodLo(double a, double b) {
  const double p = a * b;
  if (!std::isfinite(p) || p == 0.0) return p == 0.0 && a != 0.0 && b != 0.0 ? down(0.0) : p;
  return std::fma(a, b, -p) < 0.0 ? down(p) : p;
}
double prodHi(double a, double b) {
  const double p = a * b;
  if (!std::isfinite(p) || p == 0.0) return p == 0.0 && a != 0.0 && b != 0.0 ? up(0.0) : p;
  return std::fma(a, b, -p) > 0.0 ? up(p) : p;
}
Interval mul(const Interval& a, const Interval& b) {
  if ((a.lo == 0.0 && a.hi == 0.0) || (b.lo == 0.0 && b.hi == 0.0)) return {0.0, 0.0};
  const double x[4] = {a.lo, a.lo, a.hi, a.hi};
  const double y[4] = {b.lo, b.hi, b.lo, b.hi};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < 4; ++k) {
    lo = std::min(lo, prodLo(x[k], y[k]));
    hi = std::max(hi, prodHi(x[k], y[k]));
  }
  return {lo, hi};
}
/// Dense second-order forward mode without skipping anything (the code before decision 150).
struct Dense {
  Interval v;
  std::vector<Interval> d, h;
};
Dense seed(Interval v, std::size_t q, std::size_t i) {
  Dense r{v, std::vector<Interval>(q, Interval(0.0)), std::vector<Interval>(q * q, Interval(0.0))};
  r.d[i] = Interval(1.0);
  return r;
}
Dense add(const Dense& a, const Dense& b, double sign) {
  Dense r{sign > 0 ? a.v + b.v : a.v - b.v, a.d, a.h};
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = sign > 0 ? a.d[i] + b.d[i] : a.d[i] - b.d[i];
  for (std::size_t k = 0; k < a.h.size(); ++k) r.h[k] = sign > 0 ? a.h[k] + b.h[k] : a.h[k] - b.h[k];
  return r;
}
Dense mul(const Dense& a, const Dense& b) {
  const std::size_t q = a.d.size();
  Dense r{a.v * b.v, a.d, a.h};
  for (std::size_t i = 0; i < q; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  for (std::size_t i = 0; i < q; ++i)
    for (std::size_t j = 0; j < q; ++j)
      r.h[i * q + j] = a.h[i * q + j] * b.v + a.v * b.h[i * q + j] + (a.d[i] * b.d[j] + a.d[j] * b.d[i]);
  return r;
}
Dense sin(const Dense& a) {
  const std::size_t q = a.d.size();
  const Interval f0 = tubewalk::core::sin(a.v), f1 = tubewalk::core::cos(a.v), f2 = -f0;
  Dense r{f0, a.d, a.h};
  for (std::size_t i = 0; i < q; ++i) r.d[i] = f1 * a.d[i];
  for (std::size_t i = 0; i < q; ++i)
    for (std::size_t j = 0; j < q; ++j) r.h[i * q + j] = f1 * a.h[i * q + j] + f2 * (a.d[i] * a.d[j]);
  return r;
}
}  // namespace reference

// Decision 159: a zero numerator gives the exact [0, 0] (0 / b = 0 for every b without 0), so the
// gradient of T/m has exact zeros in every other variable's column (which the forward modes skip)
// instead of ±4.9e-324; a numerator that only touches 0 still rounds outward, and a denominator
// with 0 still gives the whole line.
TEST(Interval, ZeroOverAnIntervalIsExactlyZero) {
  const Interval z = Interval(0.0) / Interval(0.034);
  EXPECT_EQ(z.lo, 0.0);
  EXPECT_EQ(z.hi, 0.0);
  EXPECT_EQ((Interval(-0.0, 0.0) / Interval(-2.0, -1.0)).hi, 0.0);
  const Interval touch = Interval(0.0, 1.0) / Interval(3.0);
  EXPECT_LT(touch.lo, 0.0);  // [0, 1]/3: the lower end 0/3 = 0 is still stepped outward with the upper one
  EXPECT_GT(touch.hi, 1.0 / 3.0);
  EXPECT_EQ((Interval(0.0) / Interval(-1.0, 1.0)).hi, std::numeric_limits<double>::infinity());
  const tubewalk::core::IntervalDual T(Interval(0.1, 0.6), 3, 2);
  const tubewalk::core::IntervalDual q = T / tubewalk::core::IntervalDual(Interval(0.034));
  ASSERT_EQ(q.d.size(), 3u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(q.d[i].lo, 0.0) << i;
    EXPECT_EQ(q.d[i].hi, 0.0) << i;
  }
  EXPECT_TRUE(q.d[2].contains(1.0 / 0.034));
}

TEST(Interval, FastProductAndRoundingMatchTheReference) {
  // Every sign case of both operands, zero and degenerate ends, tiny and large magnitudes.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-3.0, 3.0), e(-300.0, 300.0), pick(0.0, 1.0);
  auto end = [&]() {
    const double r = pick(rng);
    if (r < 0.1) return 0.0;
    if (r < 0.15) return -0.0;
    if (r < 0.3) return u(rng) * std::pow(10.0, e(rng));
    if (r < 0.35) return 1.0;
    return u(rng);
  };
  int cases[9] = {};
  for (int t = 0; t < 200000; ++t) {
    double a0 = end(), a1 = end(), b0 = end(), b1 = end();
    if (a0 > a1) std::swap(a0, a1);
    if (b0 > b1) std::swap(b0, b1);
    const Interval a(a0, a1), b(b0, b1);
    const Interval got = a * b, want = reference::mul(a, b);
    // The four end products in long double (wider exponent: none underflows or overflows here).
    bool underflow = false;
    for (double x : {a0, a1})
      for (double y : {b0, b1}) {
        const long double p = static_cast<long double>(x) * static_cast<long double>(y);
        ASSERT_LE(static_cast<long double>(got.lo), p) << a << " * " << b;
        ASSERT_GE(static_cast<long double>(got.hi), p) << a << " * " << b;
        underflow = underflow || (p != 0.0L && std::abs(p) < 0x1p-968L);
      }
    // Products below 2^-968: the reference's FMA test can miss their rounding (it left
    // 1.888e-50 · 5.100e-262 unrounded), the fast code widens them always; only the enclosure
    // above is required there.
    if (underflow) continue;
    ASSERT_EQ(got.lo, want.lo) << a << " * " << b;
    ASSERT_EQ(got.hi, want.hi) << a << " * " << b;
    ++cases[(a.lo >= 0.0 ? 0 : a.hi <= 0.0 ? 1 : 2) * 3 + (b.lo >= 0.0 ? 0 : b.hi <= 0.0 ? 1 : 2)];
    // Sums and quotients round their ends by one ulp exactly when inexact.
    const double s = a0 + b0;
    const Interval sum = Interval(a0) + Interval(b0);
    const double err = (a0 - (s - (s - a0))) + (b0 - (s - a0));
    ASSERT_EQ(sum.lo, err < 0.0 ? reference::down(s) : s) << a0 << " + " << b0;
    ASSERT_EQ(sum.hi, err > 0.0 ? reference::up(s) : s) << a0 << " + " << b0;
    if (b0 > 0.0) {
      const Interval q = Interval(a0) / Interval(b0);
      if (a0 == 0.0) {  // 0 / b is exact: [0, 0], no outward step (decision 159)
        ASSERT_EQ(q.lo, 0.0);
        ASSERT_EQ(q.hi, 0.0);
      } else {
        ASSERT_EQ(q.lo, reference::down(a0 / b0));
        ASSERT_EQ(q.hi, reference::up(a0 / b0));
      }
    }
  }
  for (int c : cases) EXPECT_GT(c, 1000);  // every one of the nine sign cases was exercised
  // Infinite ends keep the general path (∞·0 gives no information: the whole line).
  const double inf = std::numeric_limits<double>::infinity();
  const Interval w = Interval(-inf, 2.0) * Interval(0.0, 3.0);
  EXPECT_EQ(w.lo, -inf);
  EXPECT_EQ(w.hi, inf);
  const Interval w2 = Interval(-inf, -1.0) * Interval(2.0, 3.0);
  EXPECT_EQ(w2.lo, -inf);
  EXPECT_EQ(w2.hi, -2.0);
}

TEST(IntervalHessian, SkippingExactZerosMatchesTheDenseForwardMode) {
  // q = 4 variables, of which the functions use some: most gradient and Hessian entries are exact
  // zeros, which the fast operations skip. Every entry must equal the dense computation.
  const std::size_t q = 4;
  const Interval X(0.2, 0.9), Y(-0.5, 0.4), Z(1.0, 1.5), V(-2.0, -1.0);
  const IntervalHessian x(X, 4, 0), y(Y, 4, 1), z(Z, 4, 2), v(V, 4, 3);
  const reference::Dense rx = reference::seed(X, q, 0), ry = reference::seed(Y, q, 1), rz = reference::seed(Z, q, 2),
                         rv = reference::seed(V, q, 3);
  const IntervalHessian c(0.25);
  reference::Dense rc{Interval(0.25), std::vector<Interval>(q, Interval(0.0)), std::vector<Interval>(q * q, Interval(0.0))};
  const IntervalHessian f = sin(x) * y + x * z - c * (z - v) + sin(y * v) * x;
  using reference::add;
  using reference::mul;
  const reference::Dense rf = add(add(add(mul(reference::sin(rx), ry), mul(rx, rz), 1.0), mul(rc, add(rz, rv, -1.0)), -1.0),
                                  mul(reference::sin(mul(ry, rv)), rx), 1.0);
  EXPECT_EQ(f.v, rf.v);
  int zeros = 0;
  for (std::size_t i = 0; i < q; ++i) {
    EXPECT_EQ(f.d[i], rf.d[i]) << i;
    for (std::size_t j = 0; j < q; ++j) {
      EXPECT_EQ(f.hess(i, j), rf.h[i * q + j]) << i << " " << j;
      zeros += rf.h[i * q + j] == Interval(0.0) ? 1 : 0;
    }
  }
  EXPECT_GE(zeros, 3);  // (z, z), (v, v), (z, v): skipped terms, and the non-zero ones agree too
  EXPECT_FALSE(f.hess(0, 1) == Interval(0.0));
  // A constant factor on the right (the fast path of a·c).
  const IntervalHessian g = (sin(x) * z) * IntervalHessian(Interval(3.0, 3.5));
  reference::Dense r3{Interval(3.0, 3.5), std::vector<Interval>(q, Interval(0.0)), std::vector<Interval>(q * q, Interval(0.0))};
  const reference::Dense rg = mul(mul(reference::sin(rx), rz), r3);
  EXPECT_EQ(g.v, rg.v);
  for (std::size_t i = 0; i < q; ++i) {
    EXPECT_EQ(g.d[i], rg.d[i]) << i;
    for (std::size_t j = 0; j < q; ++j) EXPECT_EQ(g.hess(i, j), rg.h[i * q + j]) << i << " " << j;
  }
}

TEST(IntervalBuffer, HeapFallbackKeepsEntriesThroughCopiesMovesAndResizes) {
  // Decision 176: up to N entries inline, more on the heap. Every transition keeps the entries.
  using Buf = IntervalBuffer<4>;
  Buf a(3, Interval(1.0, 2.0));
  a[1] = Interval(-3.0, 4.0);
  a.resize(9);  // inline → heap: the three entries kept, the new ones [0, 0]
  ASSERT_EQ(a.size(), 9U);
  EXPECT_EQ(a[0], Interval(1.0, 2.0));
  EXPECT_EQ(a[1], Interval(-3.0, 4.0));
  EXPECT_EQ(a[2], Interval(1.0, 2.0));
  for (std::size_t i = 3; i < 9; ++i) EXPECT_EQ(a[i], Interval(0.0)) << i;
  a[8] = Interval(5.0, 6.0);
  const Buf b = a;  // copy of a heap buffer
  EXPECT_TRUE(b == a);
  Buf c(2, Interval(7.0));
  c = a;  // inline → heap by assignment
  EXPECT_TRUE(c == a);
  Buf d = std::move(c);  // move of a heap buffer
  EXPECT_TRUE(d == a);
  EXPECT_TRUE(c.empty());  // NOLINT(bugprone-use-after-move): moved-from is empty
  Buf e(2, Interval(-1.0, 1.0));
  d = e;  // a smaller one into a heap buffer
  EXPECT_TRUE(d == e);
  Buf f = std::move(e);  // move of an inline buffer
  EXPECT_EQ(f.size(), 2U);
  EXPECT_EQ(f[1], Interval(-1.0, 1.0));
  f.assign(6, f[0]);  // the value is an entry of the buffer itself
  for (const Interval& x : f) EXPECT_EQ(x, Interval(-1.0, 1.0));
  const Buf& self = f;
  f = self;  // self-assignment keeps the entries
  EXPECT_EQ(f.size(), 6U);
  EXPECT_FALSE(f == a);
  EXPECT_THROW(static_cast<void>(f.at(6)), std::out_of_range);
}

TEST(IntervalHessian, MoreVariablesThanTheInlineCapacityGiveTheSameEntries) {
  // The same function of four variables seeded as four of q = 5 (gradient and Hessian inline) and
  // as four of q = 12 (both on the heap, past kInlineGradient = 8 and its square). Each entry of the
  // forward modes is computed from the same entries of the operands alone, so every entry of the
  // large case is the corresponding one of the small case, and each of the eight unused variables
  // of the large case has the entries of the small case's one unused variable (slot 4; not always
  // [0, 0]: IntervalDual's quotient rounds a zero numerator outward).
  const Interval X(0.2, 0.9), Y(-0.5, 0.4), Z(1.0, 1.5), V(-2.0, -1.0);
  const std::size_t small = 5, big = 12;
  ASSERT_LE(small, kInlineGradient);
  ASSERT_GT(big, kInlineGradient);
  auto fh = [](const IntervalHessian& x, const IntervalHessian& y, const IntervalHessian& z, const IntervalHessian& v) {
    VectorX<IntervalHessian> s(3);  // through Eigen temporaries, as DiscreteModel::step
    s << x, y * z, v;
    VectorX<IntervalHessian> t = s + IntervalHessian(0.5) * s;
    t = t * IntervalHessian(Interval(1.0, 1.25));
    return sin(t[0]) * t[1] + exp(t[2] * x) / z - cos(y * v) * IntervalHessian(2.0) + sqrt(z) * tan(y) + log(z) * pow(v, 3);
  };
  auto fd = [](const IntervalDual& x, const IntervalDual& y, const IntervalDual& z, const IntervalDual& v) {
    VectorX<IntervalDual> s(3);
    s << x, y * z, v;
    VectorX<IntervalDual> t = s + IntervalDual(0.5) * s;
    return sin(t[0]) * t[1] + exp(t[2] * x) / z - cos(y * v) * IntervalDual(2.0) + sqrt(z) * tan(y) + log(z) * pow(v, 3);
  };
  const int ns = static_cast<int>(small), nb = static_cast<int>(big);
  const IntervalHessian hs = fh(IntervalHessian(X, ns, 0), IntervalHessian(Y, ns, 1), IntervalHessian(Z, ns, 2), IntervalHessian(V, ns, 3));
  const IntervalHessian hb = fh(IntervalHessian(X, nb, 0), IntervalHessian(Y, nb, 5), IntervalHessian(Z, nb, 9), IntervalHessian(V, nb, 11));
  const IntervalDual ds = fd(IntervalDual(X, ns, 0), IntervalDual(Y, ns, 1), IntervalDual(Z, ns, 2), IntervalDual(V, ns, 3));
  const IntervalDual db = fd(IntervalDual(X, nb, 0), IntervalDual(Y, nb, 5), IntervalDual(Z, nb, 9), IntervalDual(V, nb, 11));
  ASSERT_EQ(hb.size(), big);
  ASSERT_EQ(hb.h.size(), big * (big + 1) / 2);  // the stored upper triangle (decision 183)
  ASSERT_EQ(db.d.size(), big);
  EXPECT_EQ(hs.v, hb.v);
  EXPECT_EQ(ds.v, db.v);
  std::vector<std::size_t> slot(big, 4);  // unused: the small case's slot 4
  slot[0] = 0;
  slot[5] = 1;
  slot[9] = 2;
  slot[11] = 3;
  int non_zero = 0;
  for (std::size_t i = 0; i < big; ++i) {
    EXPECT_EQ(hb.d[i], hs.d[slot[i]]) << i;
    EXPECT_EQ(db.d[i], ds.d[slot[i]]) << i;
    for (std::size_t j = 0; j < big; ++j) {
      EXPECT_EQ(hb.hess(i, j), hs.hess(slot[i], slot[j])) << i << " " << j;
      non_zero += hs.hess(slot[i], slot[j]) == Interval(0.0) ? 0 : 1;
    }
  }
  EXPECT_GE(non_zero, 10);  // the comparison is not between zeros only
}

TEST(IntervalHessian, PointFactorsGiveTheGeneralProductBitForBit) {
  // Decision 179: c·H, H·c and c·b' for a point c take the two end products directly. Every entry
  // must have the bits of the general interval product (signed zeros, infinities, underflow).
  auto bits = [](const Interval& x) { return std::make_pair(std::bit_cast<std::uint64_t>(x.lo), std::bit_cast<std::uint64_t>(x.hi)); };
  const double inf = std::numeric_limits<double>::infinity();
  const double tiny = std::numeric_limits<double>::denorm_min();
  const std::vector<double> points = {0.25, -0.25, 2.0, -3.0, 1e-300, -1e300, 0.1, -0.1};
  const std::vector<Interval> xs = {Interval(1.0, 2.0),   Interval(-2.0, -1.0), Interval(-1.0, 3.0), Interval(0.0, 5.0),
                                    Interval(-0.0, 5.0),  Interval(-5.0, 0.0),  Interval(-5.0, -0.0), Interval(0.0, 0.0),
                                    Interval(-0.0, -0.0), Interval(-tiny, tiny), Interval(3.0, 3.0), Interval(-inf, 1.0),
                                    Interval(-1.0, inf),  Interval(-inf, inf),  Interval(1e-200, 1e-100), Interval(-1e300, 1e300)};
  const std::size_t q = xs.size();
  IntervalHessian H(Interval(1.0, 2.0));
  IntervalDual D(Interval(1.0, 2.0));
  H.d.assign(q, Interval(0.0));
  H.h.assign(IntervalHessian::triSize(q), Interval(0.0));
  D.d.assign(q, Interval(0.0));
  for (std::size_t i = 0; i < q; ++i) {
    H.d[i] = xs[i];
    D.d[i] = xs[i];
    for (std::size_t j = i; j < q; ++j) H.h[IntervalHessian::triIndex(q, i, j)] = xs[(i + j) % q];
  }
  for (const double k : points) {
    const Interval c(k);
    const IntervalHessian left = IntervalHessian(c) * H, right = H * IntervalHessian(c);
    const IntervalDual dl = IntervalDual(c) * D;
    for (std::size_t i = 0; i < q; ++i) {
      EXPECT_EQ(bits(left.d[i]), bits(c * xs[i])) << k << " " << i;
      EXPECT_EQ(bits(right.d[i]), bits(xs[i] * c)) << k << " " << i;
      EXPECT_EQ(bits(dl.d[i]), bits(c * xs[i])) << k << " " << i;
      for (std::size_t j = 0; j < q; ++j) {
        EXPECT_EQ(bits(left.hess(i, j)), bits(c * H.hess(i, j))) << k << " " << i << " " << j;
        EXPECT_EQ(bits(right.hess(i, j)), bits(H.hess(i, j) * c)) << k << " " << i << " " << j;
        EXPECT_EQ(bits(H.hess(i, j)), bits(xs[(i + j) % q])) << i << " " << j;  // both orders of the triangle
      }
    }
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
