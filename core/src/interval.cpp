#include "tubewalk/core/interval.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <numbers>
#include <ostream>
#include <stdexcept>

// FMA clones (decisions 175, 178): on x86-64 with GCC and glibc a function marked
// TUBEWALK_FMA_CLONES is compiled twice, with and without the FMA instructions, and an ifunc picks
// one at load time. TUBEWALK_ALWAYS_INLINE makes the rounding helpers part of each clone.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__gnu_linux__)
#define TUBEWALK_FMA_CLONES __attribute__((target_clones("fma", "default")))
#define TUBEWALK_ALWAYS_INLINE __attribute__((always_inline))
#else
#define TUBEWALK_FMA_CLONES
#define TUBEWALK_ALWAYS_INLINE
#endif

namespace tubewalk::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// std::nextafter(v, −∞) and (v, +∞) by their bit patterns (the same results, inline: the libm
/// call was 4 % of a three-node design's profile): for finite non-zero v the neighbour is the
/// next integer of the IEEE bits away from or towards 0; ±0 steps to ∓/± the smallest subnormal.
TUBEWALK_ALWAYS_INLINE inline double nextDown(double v) {
  if (!(v == v) || v == -kInf) return v;  // NaN, −∞
  if (v == 0.0) return -std::numeric_limits<double>::denorm_min();
  const auto b = std::bit_cast<std::uint64_t>(v);
  return std::bit_cast<double>(v > 0.0 ? b - 1 : b + 1);
}
TUBEWALK_ALWAYS_INLINE inline double nextUp(double v) {
  if (!(v == v) || v == kInf) return v;
  if (v == 0.0) return std::numeric_limits<double>::denorm_min();
  const auto b = std::bit_cast<std::uint64_t>(v);
  return std::bit_cast<double>(v > 0.0 ? b + 1 : b - 1);
}
TUBEWALK_ALWAYS_INLINE inline double down(double v, int ulps = 1) {
  for (int i = 0; i < ulps; ++i) v = nextDown(v);
  return v;
}
TUBEWALK_ALWAYS_INLINE inline double up(double v, int ulps = 1) {
  for (int i = 0; i < ulps; ++i) v = nextUp(v);
  return v;
}
/// Does [a, b] contain c + 2kπ for some integer k? Conservative: near misses count as hits.
bool containsPeriodicPoint(double a, double b, double c) {
  const double two_pi = 2.0 * std::numbers::pi;
  const double tol = 1e-9 * (1.0 + std::abs(a) + std::abs(b));
  const double k = std::ceil((a - c - tol) / two_pi);
  return c + k * two_pi <= b + tol;
}
constexpr int kLibmUlps = 4;


// Exact rounding errors (TwoSum, FMA) decide whether an end point needs widening: exact results
// (sums with 0, products by 0 or 1, …) stay exact, so constant Jacobian entries stay degenerate.
inline double twoSumError(double a, double b, double s) {
  const double bb = s - a;
  return (a - (s - bb)) + (b - bb);
}
inline double sumLo(double a, double b) {
  const double s = a + b;
  if (!std::isfinite(s)) return s;
  return twoSumError(a, b, s) < 0.0 ? down(s) : s;
}
inline double sumHi(double a, double b) {
  const double s = a + b;
  if (!std::isfinite(s)) return s;
  return twoSumError(a, b, s) > 0.0 ? up(s) : s;
}
// The error of a product is a double (so FMA returns it exactly) only when |a·b| ≥ 2^−969; below
// that FMA may round it to 0 and leave the end unrounded: such ends are widened by one ulp always.
constexpr double kExactProductMin = 0x1p-968;
TUBEWALK_ALWAYS_INLINE inline double prodLo(double a, double b) {
  const double p = a * b;
  if (!std::isfinite(p) || p == 0.0) return p == 0.0 && a != 0.0 && b != 0.0 ? down(0.0) : p;
  if (std::abs(p) < kExactProductMin) return down(p);
  return std::fma(a, b, -p) < 0.0 ? down(p) : p;
}
TUBEWALK_ALWAYS_INLINE inline double prodHi(double a, double b) {
  const double p = a * b;
  if (!std::isfinite(p) || p == 0.0) return p == 0.0 && a != 0.0 && b != 0.0 ? up(0.0) : p;
  if (std::abs(p) < kExactProductMin) return up(p);
  return std::fma(a, b, -p) > 0.0 ? up(p) : p;
}

}  // namespace

Interval Interval::hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}

// The arithmetic proper has internal linkage (decision 163): the exported operators below are
// interposable in the shared library (-fPIC), so GCC calls them through the PLT even from this
// file and never inlines them; the forward modes further down (IntervalDual, IntervalHessian)
// call these instead, the same code, so the same intervals.
namespace {
inline Interval addI(const Interval& a, const Interval& b) { return {sumLo(a.lo, b.lo), sumHi(a.hi, b.hi)}; }
inline Interval subI(const Interval& a, const Interval& b) { return {sumLo(a.lo, -b.hi), sumHi(a.hi, -b.lo)}; }
inline Interval negI(const Interval& a) { return {-a.hi, -a.lo}; }
/// The product proper, inlined into its callers: mulI below, and the hot loops of the forward
/// modes, which carry FMA clones themselves (decision 178) so that the product is not a call there.
TUBEWALK_ALWAYS_INLINE inline Interval mulBody(const Interval& a, const Interval& b) {
  if (a.degenerate() && a.lo == 0.0) return {0.0, 0.0};
  if (b.degenerate() && b.lo == 0.0) return {0.0, 0.0};
  if (std::isfinite(a.lo) && std::isfinite(a.hi) && std::isfinite(b.lo) && std::isfinite(b.hi)) {
    // By the signs of the ends (the classical nine cases): the products that can be extreme.
    // prodLo/prodHi round the exact product down/up, monotonically, so the minimum of the
    // rounded products is the rounded minimum: the same ends as the four-product loop below.
    if (a.lo >= 0.0) {
      if (b.lo >= 0.0) return {prodLo(a.lo, b.lo), prodHi(a.hi, b.hi)};
      if (b.hi <= 0.0) return {prodLo(a.hi, b.lo), prodHi(a.lo, b.hi)};
      return {prodLo(a.hi, b.lo), prodHi(a.hi, b.hi)};
    }
    if (a.hi <= 0.0) {
      if (b.lo >= 0.0) return {prodLo(a.lo, b.hi), prodHi(a.hi, b.lo)};
      if (b.hi <= 0.0) return {prodLo(a.hi, b.hi), prodHi(a.lo, b.lo)};
      return {prodLo(a.lo, b.hi), prodHi(a.lo, b.lo)};
    }
    if (b.lo >= 0.0) return {prodLo(a.lo, b.hi), prodHi(a.hi, b.hi)};
    if (b.hi <= 0.0) return {prodLo(a.hi, b.lo), prodHi(a.lo, b.lo)};
    return {std::min(prodLo(a.lo, b.hi), prodLo(a.hi, b.lo)), std::max(prodHi(a.lo, b.lo), prodHi(a.hi, b.hi))};
  }
  const double x[4] = {a.lo, a.lo, a.hi, a.hi};
  const double y[4] = {b.lo, b.hi, b.lo, b.hi};
  double lo = kInf, hi = -kInf;
  for (int k = 0; k < 4; ++k) {
    if (std::isnan(x[k] * y[k])) return {-kInf, kInf};
    lo = std::min(lo, prodLo(x[k], y[k]));
    hi = std::max(hi, prodHi(x[k], y[k]));
  }
  return {lo, hi};
}
// On x86-64 with GCC and glibc the product also has an FMA clone, picked at load time on CPUs
// with FMA (decision 175): without -mfma, std::fma in prodLo/prodHi is a libm call; the clone
// computes it with the instruction. fma is correctly rounded either way: the same intervals.
TUBEWALK_FMA_CLONES inline Interval mulI(const Interval& a, const Interval& b) { return mulBody(a, b); }

}  // namespace

Interval operator+(const Interval& a, const Interval& b) { return addI(a, b); }
Interval operator-(const Interval& a, const Interval& b) { return subI(a, b); }
Interval operator-(const Interval& a) { return negI(a); }
Interval operator*(const Interval& a, const Interval& b) { return mulI(a, b); }

Interval operator/(const Interval& a, const Interval& b) {
  if (b.lo <= 0.0 && b.hi >= 0.0) return {-kInf, kInf};
  // 0 / b is exactly 0 for every b without 0 (decision 159): no outward step, so an exact zero
  // (a derivative that is identically 0, e.g. of T/m with respect to every other variable) stays
  // the [0, 0] that the forward modes skip (decision 150).
  if (a.lo == 0.0 && a.hi == 0.0) return {0.0, 0.0};
  const double q[4] = {a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi};
  double lo = q[0], hi = q[0];
  for (double v : q) {
    if (std::isnan(v)) return {-kInf, kInf};  // ∞/∞: no information
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {down(lo), up(hi)};
}

Interval& Interval::operator+=(const Interval& o) { return *this = *this + o; }
Interval& Interval::operator-=(const Interval& o) { return *this = *this - o; }
Interval& Interval::operator*=(const Interval& o) { return *this = *this * o; }
Interval& Interval::operator/=(const Interval& o) { return *this = *this / o; }

Interval sin(const Interval& a) {
  if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || a.hi - a.lo >= 2.0 * std::numbers::pi) return {-1.0, 1.0};
  const double s1 = std::sin(a.lo), s2 = std::sin(a.hi);
  double lo = std::max(-1.0, down(std::min(s1, s2), kLibmUlps));
  double hi = std::min(1.0, up(std::max(s1, s2), kLibmUlps));
  if (containsPeriodicPoint(a.lo, a.hi, 0.5 * std::numbers::pi)) hi = 1.0;
  if (containsPeriodicPoint(a.lo, a.hi, -0.5 * std::numbers::pi)) lo = -1.0;
  return {lo, hi};
}

Interval cos(const Interval& a) {
  if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || a.hi - a.lo >= 2.0 * std::numbers::pi) return {-1.0, 1.0};
  const double c1 = std::cos(a.lo), c2 = std::cos(a.hi);
  double lo = std::max(-1.0, down(std::min(c1, c2), kLibmUlps));
  double hi = std::min(1.0, up(std::max(c1, c2), kLibmUlps));
  if (containsPeriodicPoint(a.lo, a.hi, 0.0)) hi = 1.0;
  if (containsPeriodicPoint(a.lo, a.hi, std::numbers::pi)) lo = -1.0;
  return {lo, hi};
}

Interval sqrt(const Interval& a) {
  if (a.hi < 0.0) throw std::domain_error("interval sqrt of a negative interval");
  const double lo = a.lo <= 0.0 ? 0.0 : std::max(0.0, down(std::sqrt(a.lo)));
  return {lo, up(std::sqrt(a.hi))};
}

Interval sqr(const Interval& a) {
  const double l2 = a.lo * a.lo, h2 = a.hi * a.hi;
  if (a.lo <= 0.0 && a.hi >= 0.0) return {0.0, up(std::max(l2, h2))};
  return {std::max(0.0, down(std::min(l2, h2))), up(std::max(l2, h2))};
}

Interval abs(const Interval& a) {
  if (a.lo >= 0.0) return a;
  if (a.hi <= 0.0) return -a;
  return {0.0, std::max(-a.lo, a.hi)};
}

Interval tan(const Interval& a) {
  if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || a.hi - a.lo >= std::numbers::pi) return {-kInf, kInf};
  if (containsPeriodicPoint(a.lo, a.hi, 0.5 * std::numbers::pi) ||
      containsPeriodicPoint(a.lo, a.hi, -0.5 * std::numbers::pi))
    return {-kInf, kInf};
  return {down(std::tan(a.lo), kLibmUlps), up(std::tan(a.hi), kLibmUlps)};
}

Interval exp(const Interval& a) {
  return {std::max(0.0, down(std::exp(a.lo), kLibmUlps)), up(std::exp(a.hi), kLibmUlps)};
}

Interval log(const Interval& a) {
  if (!(a.hi > 0.0)) throw std::domain_error("interval log of a non-positive interval");
  const double lo = a.lo <= 0.0 ? -kInf : down(std::log(a.lo), kLibmUlps);
  return {lo, up(std::log(a.hi), kLibmUlps)};
}

namespace {
/// Bounds on v^k for v ≥ 0 by k − 1 outward-rounded products.
double powDown(double v, int k) {
  double r = 1.0;
  for (int i = 0; i < k; ++i) r = prodLo(r, v);
  return std::max(0.0, r);
}
double powUp(double v, int k) {
  double r = 1.0;
  for (int i = 0; i < k; ++i) r = prodHi(r, v);
  return r;
}
}  // namespace

Interval pow(const Interval& a, int k) {
  if (k < 0) return Interval(1.0) / pow(a, -k);
  if (k == 0) return {1.0, 1.0};
  if (k == 1) return a;
  if (k % 2 == 0) {
    const Interval m = abs(a);
    return {powDown(m.lo, k), powUp(m.hi, k)};
  }
  // odd: monotone increasing
  const double lo = a.lo >= 0.0 ? powDown(a.lo, k) : -powUp(-a.lo, k);
  const double hi = a.hi >= 0.0 ? powUp(a.hi, k) : -powDown(-a.hi, k);
  return {lo, hi};
}

Interval min(const Interval& a, const Interval& b) { return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)}; }
Interval max(const Interval& a, const Interval& b) { return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)}; }

bool operator==(const Interval& a, const Interval& b) { return a.lo == b.lo && a.hi == b.hi; }

std::ostream& operator<<(std::ostream& os, const Interval& a) { return os << '[' << a.lo << ", " << a.hi << ']'; }

// ---------------------------------------------------------------------------------------------
namespace {
/// Exactly [0, 0] (either sign of zero).
inline bool isZero(const Interval& x) { return x.lo == 0.0 && x.hi == 0.0; }
/// x·y and x + y, skipping what is exactly zero: the same intervals as operator* and operator+
/// (which return [0, 0] for a zero factor and x exactly for x + [0, 0]), without the calls.
inline Interval mulZ(const Interval& x, const Interval& y) { return isZero(x) || isZero(y) ? Interval(0.0) : mulI(x, y); }
/// mulZ with the product inlined: only in functions with FMA clones (else std::fma is a call).
TUBEWALK_ALWAYS_INLINE inline Interval mulZF(const Interval& x, const Interval& y) {
  return isZero(x) || isZero(y) ? Interval(0.0) : mulBody(x, y);
}
/// c·x (c_left) or x·c for a point c = [k, k] (finite, k ≠ 0): mulZF's result without its tests
/// on c (decision 179). For a finite x that is not [0, 0], every one of mulBody's nine sign cases
/// takes these two end products (k > 0: lo from x.lo, hi from x.hi; k < 0: crossed), operands in
/// the same order; a non-finite x goes through mulBody.
TUBEWALK_ALWAYS_INLINE inline Interval mulByPoint(const Interval& c, const Interval& x, bool c_left) {
  if (isZero(x)) return Interval(0.0);
  if (!std::isfinite(x.lo) || !std::isfinite(x.hi)) return c_left ? mulBody(c, x) : mulBody(x, c);
  const double k = c.lo;
  if (k > 0.0) return c_left ? Interval(prodLo(k, x.lo), prodHi(k, x.hi)) : Interval(prodLo(x.lo, k), prodHi(x.hi, k));
  return c_left ? Interval(prodLo(k, x.hi), prodHi(k, x.lo)) : Interval(prodLo(x.hi, k), prodHi(x.lo, k));
}
/// Is c a point that mulByPoint takes (degenerate, finite, non-zero)?
inline bool isPoint(const Interval& c) { return c.lo == c.hi && std::isfinite(c.lo) && c.lo != 0.0; }
inline Interval addZ(const Interval& x, const Interval& y) {
  if (isZero(y)) return x;
  if (isZero(x)) return y;
  return addI(x, y);
}
}  // namespace

namespace {
/// Gradients of a and b with a common size (a constant has an empty gradient).
std::size_t commonSize(const IntervalDual& a, const IntervalDual& b) {
  if (!a.d.empty() && !b.d.empty() && a.d.size() != b.d.size())
    throw std::invalid_argument("IntervalDual: gradients of different sizes");
  return std::max(a.d.size(), b.d.size());
}
Interval grad(const IntervalDual& a, std::size_t i) { return a.d.empty() ? Interval(0.0) : a.d[i]; }
const Interval kZeroD(0.0);
}  // namespace

IntervalDual::IntervalDual(Interval value, int size, int index) : v(value), d(static_cast<std::size_t>(size), Interval(0.0)) {
  d.at(static_cast<std::size_t>(index)) = Interval(1.0);
}

IntervalDual operator+(const IntervalDual& a, const IntervalDual& b) {
  IntervalDual r(addI(a.v, b.v));
  const std::size_t n = commonSize(a, b);
  if (b.d.empty()) {  // a + c: a's gradient (addZ(x, [0, 0]) = x)
    r.d = a.d;
    return r;
  }
  r.d.resizeForOverwrite(n);
  if (a.d.empty()) {  // c + b (addZ([0, 0], y) is y, or +[0, 0] for a zero y of either sign)
    for (std::size_t i = 0; i < n; ++i) r.d[i] = addZ(kZeroD, b.d[i]);
    return r;
  }
  for (std::size_t i = 0; i < n; ++i) r.d[i] = addZ(a.d[i], b.d[i]);
  return r;
}
IntervalDual operator-(const IntervalDual& a, const IntervalDual& b) {
  IntervalDual r(subI(a.v, b.v));
  const std::size_t n = commonSize(a, b);
  r.d.resizeForOverwrite(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Interval x = grad(a, i), y = grad(b, i);
    r.d[i] = isZero(y) ? x : isZero(x) ? negI(y) : subI(x, y);
  }
  return r;
}
IntervalDual operator-(const IntervalDual& a) {
  IntervalDual r(-a.v);
  r.d.resizeForOverwrite(a.d.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = -a.d[i];
  return r;
}
namespace {
// The hot loops of the forward modes with FMA clones and the products inlined (decision 178):
// the same operations in the same order as before, so the same intervals.
TUBEWALK_FMA_CLONES IntervalDual dualProduct(const IntervalDual& a, const IntervalDual& b) {
  IntervalDual r(mulBody(a.v, b.v));
  const std::size_t n = commonSize(a, b);
  r.d.resizeForOverwrite(n);
  const Interval* ad = a.d.empty() ? nullptr : a.d.data();
  const Interval* bd = b.d.empty() ? nullptr : b.d.data();
  if (ad == nullptr && bd != nullptr && isPoint(a.v)) {
    // c·b for a point c: addZ(+[0, 0], c·b'_i) is c·b'_i, or +[0, 0] where b'_i is a zero (mulZF
    // gives +[0, 0] there; a product of a non-zero end never rounds to 0: prodLo/prodHi step off it).
    for (std::size_t i = 0; i < n; ++i) r.d[i] = mulByPoint(a.v, bd[i], true);
    return r;
  }
  for (std::size_t i = 0; i < n; ++i) r.d[i] = addZ(mulZF(ad != nullptr ? ad[i] : kZeroD, b.v), mulZF(a.v, bd != nullptr ? bd[i] : kZeroD));
  return r;
}
/// r.d[i] = c·a.d[i] (the chain rule of a function with derivative enclosure c).
TUBEWALK_FMA_CLONES IntervalDual dualChain(Interval value, const Interval& c, const IntervalDual& a) {
  IntervalDual r(value);
  r.d.resizeForOverwrite(a.d.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = mulZF(c, a.d[i]);
  return r;
}
}  // namespace
IntervalDual operator*(const IntervalDual& a, const IntervalDual& b) { return dualProduct(a, b); }
IntervalDual operator/(const IntervalDual& a, const IntervalDual& b) {
  IntervalDual r(a.v / b.v);
  const std::size_t n = commonSize(a, b);
  r.d.resizeForOverwrite(n);
  const Interval b2 = sqr(b.v);
  // (a/b)' = (a' b − a b') / b², evaluated as an interval extension over the whole box.
  for (std::size_t i = 0; i < n; ++i) r.d[i] = (grad(a, i) * b.v - a.v * grad(b, i)) / b2;
  return r;
}
IntervalDual sin(const IntervalDual& a) {
  const Interval s = sin(a.v);
  return dualChain(s, cos(a.v), a);
}
IntervalDual cos(const IntervalDual& a) {
  const Interval c = cos(a.v);
  return dualChain(c, -sin(a.v), a);
}
IntervalDual sqrt(const IntervalDual& a) {
  IntervalDual r(sqrt(a.v));
  r.d.resizeForOverwrite(a.d.size());
  const Interval den = Interval(2.0) * r.v;
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = a.d[i] / den;
  return r;
}

IntervalDual tan(const IntervalDual& a) {
  IntervalDual r(tan(a.v));
  const Interval dt = Interval(1.0) + sqr(r.v);
  r.d.resizeForOverwrite(a.d.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = mulZ(dt, a.d[i]);
  return r;
}
IntervalDual exp(const IntervalDual& a) {
  IntervalDual r(exp(a.v));
  r.d.resizeForOverwrite(a.d.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = mulZ(r.v, a.d[i]);
  return r;
}
IntervalDual log(const IntervalDual& a) {
  IntervalDual r(log(a.v));
  r.d.resizeForOverwrite(a.d.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = a.d[i] / a.v;
  return r;
}
IntervalDual pow(const IntervalDual& a, int k) {
  IntervalDual r(pow(a.v, k));
  r.d.resizeForOverwrite(a.d.size());
  if (k == 0) {
    for (auto& g : r.d) g = Interval(0.0);
    return r;
  }
  const Interval dk = Interval(static_cast<double>(k)) * pow(a.v, k - 1);
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = mulZ(dk, a.d[i]);
  return r;
}
IntervalDual abs(const IntervalDual& a) {
  if (a.v.lo >= 0.0) return a;
  if (a.v.hi <= 0.0) return -a;
  IntervalDual r(abs(a.v));
  r.d.resizeForOverwrite(a.d.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = Interval::hull(a.d[i], -a.d[i]);
  return r;
}
namespace {
IntervalDual pick(const IntervalDual& a, const IntervalDual& b, bool a_certain, bool b_certain, Interval v) {
  if (a_certain) return a;
  if (b_certain) return b;
  IntervalDual r(v);
  const std::size_t n = commonSize(a, b);
  r.d.resizeForOverwrite(n);
  for (std::size_t i = 0; i < n; ++i) r.d[i] = Interval::hull(grad(a, i), grad(b, i));
  return r;
}
}  // namespace
IntervalDual min(const IntervalDual& a, const IntervalDual& b) {
  return pick(a, b, a.v.hi < b.v.lo, b.v.hi < a.v.lo, min(a.v, b.v));
}
IntervalDual max(const IntervalDual& a, const IntervalDual& b) {
  return pick(a, b, a.v.lo > b.v.hi, b.v.lo > a.v.hi, max(a.v, b.v));
}

IntervalDual& IntervalDual::operator+=(const IntervalDual& o) { return *this = *this + o; }
IntervalDual& IntervalDual::operator-=(const IntervalDual& o) { return *this = *this - o; }
IntervalDual& IntervalDual::operator*=(const IntervalDual& o) { return *this = *this * o; }
IntervalDual& IntervalDual::operator/=(const IntervalDual& o) { return *this = *this / o; }

bool operator==(const IntervalDual& a, const IntervalDual& b) { return a.v == b.v && a.d == b.d; }

// ---------------------------------------------------------------------------------------------
// IntervalHessian: second-order forward mode over intervals.
//
// Exact zeros are skipped (decision 150): x·[0, 0] is [0, 0] and x + [0, 0] is x in this
// arithmetic (the early exit of operator* and the exact TwoSum test of sumLo/sumHi), so leaving
// out a term that is exactly zero gives the same interval as computing it (up to the sign of a
// zero end). Most gradient and Hessian entries of a model's intermediate values are exactly zero
// (a state that enters linearly, an input that enters one row), and the products are the cost.
// The Hessian is symmetric in every operation: the upper triangle is computed and mirrored.
namespace {
std::size_t commonSize(const IntervalHessian& a, const IntervalHessian& b) {
  if (!a.d.empty() && !b.d.empty() && a.d.size() != b.d.size())
    throw std::invalid_argument("IntervalHessian: gradients of different sizes");
  return std::max(a.d.size(), b.d.size());
}
const Interval kWhole(-kInf, kInf);
const Interval kZero(0.0);
Interval grad(const IntervalHessian& a, std::size_t i) { return a.d.empty() ? Interval(0.0) : a.d[i]; }

/// f∘a from enclosures f0 = f(a.v), f1 = f'(a.v), f2 = f''(a.v) over a's value interval.
TUBEWALK_FMA_CLONES IntervalHessian compose(const IntervalHessian& a, const Interval& f0, const Interval& f1, const Interval& f2) {
  IntervalHessian r(f0);
  const std::size_t q = a.d.size();
  if (q == 0) return r;
  r.d.resizeForOverwrite(q);
  r.h.resizeForOverwrite(IntervalHessian::triSize(q));
  for (std::size_t i = 0; i < q; ++i) r.d[i] = mulZF(f1, a.d[i]);
  const Interval* ah = a.h.empty() ? nullptr : a.h.data();
  std::size_t k = 0;  // (i, j), i ≤ j, row by row: the stored triangle's order
  for (std::size_t i = 0; i < q; ++i) {
    const Interval& di = a.d[i];
    for (std::size_t j = i; j < q; ++j, ++k) {
      const Interval t1 = ah != nullptr ? mulZF(f1, ah[k]) : kZero;
      const Interval& dj = a.d[j];
      const Interval t2 = isZero(di) || isZero(dj) ? kZero : mulZF(f2, mulBody(di, dj));
      r.h[k] = addZ(t1, t2);
    }
  }
  return r;
}
/// Value and gradient of `a`, every Hessian entry (−∞, ∞): no second derivative on the box.
IntervalHessian withoutHessian(Interval v, GradientBuffer d) {
  IntervalHessian r(v);
  const std::size_t q = d.size();
  r.d = std::move(d);
  r.h.assign(IntervalHessian::triSize(q), kWhole);
  return r;
}
/// x ± y with the zero terms skipped: x + [0, 0] is x and [0, 0] − y is −y exactly.
template <bool Subtract>
inline Interval combineZ(const Interval& x, const Interval& y) {
  if (isZero(y)) return x;
  if (isZero(x)) return Subtract ? negI(y) : y;
  return Subtract ? subI(x, y) : addI(x, y);
}
/// a ± b with the zero terms skipped.
template <bool Subtract>
IntervalHessian addOrSubtract(const IntervalHessian& a, const IntervalHessian& b) {
  IntervalHessian r(Subtract ? subI(a.v, b.v) : addI(a.v, b.v));
  const std::size_t q = commonSize(a, b);
  if (q == 0) return r;
  // a ± c for a constant c: every entry is a's own (combineZ(x, [0, 0]) = x).
  const std::size_t nt = IntervalHessian::triSize(q);
  if (b.d.empty() && b.h.empty() && a.d.size() == q && a.h.size() == nt) {
    r.d = a.d;
    r.h = a.h;
    return r;
  }
  r.d.resizeForOverwrite(q);
  r.h.resizeForOverwrite(nt);
  const Interval* ad = a.d.empty() ? nullptr : a.d.data();
  const Interval* bd = b.d.empty() ? nullptr : b.d.data();
  const Interval* ah = a.h.empty() ? nullptr : a.h.data();
  const Interval* bh = b.h.empty() ? nullptr : b.h.data();
  if (ad != nullptr && bd != nullptr && ah != nullptr && bh != nullptr) {  // the usual case, no constant
    for (std::size_t i = 0; i < q; ++i) r.d[i] = combineZ<Subtract>(ad[i], bd[i]);
    for (std::size_t k = 0; k < nt; ++k) r.h[k] = combineZ<Subtract>(ah[k], bh[k]);
    return r;
  }
  for (std::size_t i = 0; i < q; ++i) r.d[i] = combineZ<Subtract>(ad != nullptr ? ad[i] : kZero, bd != nullptr ? bd[i] : kZero);
  for (std::size_t k = 0; k < nt; ++k)
    r.h[k] = combineZ<Subtract>(ah != nullptr ? ah[k] : kZero, bh != nullptr ? bh[k] : kZero);
  return r;
}
}  // namespace

IntervalHessian::IntervalHessian(Interval value, int size, int index)
    : v(value), d(static_cast<std::size_t>(size), Interval(0.0)), h(triSize(static_cast<std::size_t>(size)), Interval(0.0)) {
  d.at(static_cast<std::size_t>(index)) = Interval(1.0);
}

IntervalHessian operator+(const IntervalHessian& a, const IntervalHessian& b) { return addOrSubtract<false>(a, b); }
IntervalHessian operator-(const IntervalHessian& a) {
  IntervalHessian r(-a.v);
  r.d.resizeForOverwrite(a.d.size());
  r.h.resizeForOverwrite(a.h.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = -a.d[i];
  for (std::size_t k = 0; k < a.h.size(); ++k) r.h[k] = -a.h[k];
  return r;
}
IntervalHessian operator-(const IntervalHessian& a, const IntervalHessian& b) { return addOrSubtract<true>(a, b); }
namespace {
/// r.h = c·a.h (c_left) or a.h·c, entry by entry, r.h sized as a.h (the stored triangle,
/// decision 183: every entry once; decision 177 multiplied the upper triangle of the full matrix
/// and mirrored it).
TUBEWALK_ALWAYS_INLINE inline void scaleHessian(const IntervalHessian& a, const Interval& c, bool c_left, IntervalHessian& r) {
  const Interval* ah = a.h.data();
  Interval* rh = r.h.data();
  const std::size_t nt = a.h.size();
  if (isPoint(c)) {
    for (std::size_t k = 0; k < nt; ++k) rh[k] = mulByPoint(c, ah[k], c_left);
    return;
  }
  for (std::size_t k = 0; k < nt; ++k) rh[k] = c_left ? mulZF(c, ah[k]) : mulZF(ah[k], c);
}
/// c·b for a constant c: the general product's terms with c's zero derivatives left out.
TUBEWALK_FMA_CLONES IntervalHessian scaled(const Interval& c, const IntervalHessian& b) {
  IntervalHessian r(mulBody(c, b.v));
  r.d.resizeForOverwrite(b.d.size());
  if (isPoint(c))
    for (std::size_t i = 0; i < b.d.size(); ++i) r.d[i] = mulByPoint(c, b.d[i], true);
  else
    for (std::size_t i = 0; i < b.d.size(); ++i) r.d[i] = mulZF(c, b.d[i]);
  r.h.resizeForOverwrite(b.h.size());
  scaleHessian(b, c, true, r);
  return r;
}
/// a·c: the general product's terms are a'·c and a''·c.
TUBEWALK_FMA_CLONES IntervalHessian scaledRight(const IntervalHessian& a, const Interval& c) {
  IntervalHessian r(mulBody(a.v, c));
  r.d.resizeForOverwrite(a.d.size());
  if (isPoint(c))
    for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = mulByPoint(c, a.d[i], false);
  else
    for (std::size_t i = 0; i < a.d.size(); ++i) r.d[i] = mulZF(a.d[i], c);
  r.h.resizeForOverwrite(a.h.size());
  scaleHessian(a, c, false, r);
  return r;
}
TUBEWALK_FMA_CLONES IntervalHessian hessianProduct(const IntervalHessian& a, const IntervalHessian& b) {
  IntervalHessian r(mulBody(a.v, b.v));
  const std::size_t q = commonSize(a, b);
  if (q == 0) return r;
  r.d.resizeForOverwrite(q);
  r.h.resizeForOverwrite(IntervalHessian::triSize(q));
  const Interval* ad = a.d.empty() ? nullptr : a.d.data();
  const Interval* bd = b.d.empty() ? nullptr : b.d.data();
  const Interval* ah = a.h.empty() ? nullptr : a.h.data();
  const Interval* bh = b.h.empty() ? nullptr : b.h.data();
  for (std::size_t i = 0; i < q; ++i) r.d[i] = addZ(mulZF(ad != nullptr ? ad[i] : kZero, b.v), mulZF(a.v, bd != nullptr ? bd[i] : kZero));
  // (ab)'' = a'' b + a b'' + a' b'ᵀ + b' a'ᵀ
  std::size_t k = 0;  // (i, j), i ≤ j, row by row: the stored triangle's order
  for (std::size_t i = 0; i < q; ++i) {
    const Interval& gai = ad != nullptr ? ad[i] : kZero;
    const Interval& gbi = bd != nullptr ? bd[i] : kZero;
    for (std::size_t j = i; j < q; ++j, ++k) {
      const Interval& gaj = ad != nullptr ? ad[j] : kZero;
      const Interval& gbj = bd != nullptr ? bd[j] : kZero;
      const Interval t1 = ah != nullptr ? mulZF(ah[k], b.v) : kZero;
      const Interval t2 = bh != nullptr ? mulZF(a.v, bh[k]) : kZero;
      r.h[k] = addZ(addZ(t1, t2), addZ(mulZF(gai, gbj), mulZF(gaj, gbi)));
    }
  }
  return r;
}
}  // namespace

IntervalHessian operator*(const IntervalHessian& a, const IntervalHessian& b) {
  if (a.d.empty() && a.h.empty()) return scaled(a.v, b);
  if (b.d.empty() && b.h.empty()) return scaledRight(a, b.v);
  return hessianProduct(a, b);
}
IntervalHessian operator/(const IntervalHessian& a, const IntervalHessian& b) {
  // a · (1/b), with (1/x)' = −1/x², (1/x)'' = 2/x³.
  const Interval inv = Interval(1.0) / b.v;
  const Interval inv2 = sqr(inv);
  return a * compose(b, inv, -inv2, Interval(2.0) * (inv2 * inv));
}
IntervalHessian sin(const IntervalHessian& a) {
  const Interval s = sin(a.v);
  return compose(a, s, cos(a.v), -s);
}
IntervalHessian cos(const IntervalHessian& a) {
  const Interval c = cos(a.v);
  return compose(a, c, -sin(a.v), -c);
}
IntervalHessian sqrt(const IntervalHessian& a) {
  const Interval r = sqrt(a.v);
  const Interval d1 = Interval(1.0) / (Interval(2.0) * r);
  // (√x)'' = −1/(4 x √x) = −d1 / (2x)
  return compose(a, r, d1, -(d1 / (Interval(2.0) * a.v)));
}
IntervalHessian tan(const IntervalHessian& a) {
  const Interval t = tan(a.v);
  const Interval d1 = Interval(1.0) + sqr(t);
  return compose(a, t, d1, Interval(2.0) * (t * d1));
}
IntervalHessian exp(const IntervalHessian& a) {
  const Interval e = exp(a.v);
  return compose(a, e, e, e);
}
IntervalHessian log(const IntervalHessian& a) {
  const Interval inv = Interval(1.0) / a.v;
  return compose(a, log(a.v), inv, -sqr(inv));
}
IntervalHessian pow(const IntervalHessian& a, int k) {
  if (k == 0) return IntervalHessian(Interval(1.0));
  if (k == 1) return a;
  const Interval d1 = Interval(static_cast<double>(k)) * pow(a.v, k - 1);
  const Interval d2 = Interval(static_cast<double>(k) * static_cast<double>(k - 1)) * pow(a.v, k - 2);
  return compose(a, pow(a.v, k), d1, d2);
}
IntervalHessian abs(const IntervalHessian& a) {
  if (a.v.lo >= 0.0) return a;
  if (a.v.hi <= 0.0) return -a;
  GradientBuffer d;
  d.resizeForOverwrite(a.d.size());
  for (std::size_t i = 0; i < a.d.size(); ++i) d[i] = Interval::hull(a.d[i], -a.d[i]);
  return withoutHessian(abs(a.v), std::move(d));
}
namespace {
IntervalHessian pick(const IntervalHessian& a, const IntervalHessian& b, bool a_certain, bool b_certain, Interval v) {
  if (a_certain) return a;
  if (b_certain) return b;
  const std::size_t q = commonSize(a, b);
  GradientBuffer d;
  d.resizeForOverwrite(q);
  for (std::size_t i = 0; i < q; ++i) d[i] = Interval::hull(grad(a, i), grad(b, i));
  return withoutHessian(v, std::move(d));
}
}  // namespace
IntervalHessian min(const IntervalHessian& a, const IntervalHessian& b) {
  return pick(a, b, a.v.hi < b.v.lo, b.v.hi < a.v.lo, min(a.v, b.v));
}
IntervalHessian max(const IntervalHessian& a, const IntervalHessian& b) {
  return pick(a, b, a.v.lo > b.v.hi, b.v.lo > a.v.hi, max(a.v, b.v));
}
IntervalHessian& IntervalHessian::operator+=(const IntervalHessian& o) { return *this = *this + o; }
IntervalHessian& IntervalHessian::operator-=(const IntervalHessian& o) { return *this = *this - o; }
IntervalHessian& IntervalHessian::operator*=(const IntervalHessian& o) { return *this = *this * o; }
IntervalHessian& IntervalHessian::operator/=(const IntervalHessian& o) { return *this = *this / o; }
bool operator==(const IntervalHessian& a, const IntervalHessian& b) { return a.v == b.v && a.d == b.d && a.h == b.h; }

}  // namespace tubewalk::core
