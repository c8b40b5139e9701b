#pragma once
/// @file interval.hpp
/// Interval arithmetic with outward rounding, and forward-mode derivatives over intervals.
///
/// `Interval` [lo, hi] encloses a real number. Every operation computes its end points in
/// round-to-nearest and then moves each end one ulp outward (four for the libm functions sin, cos,
/// tan, exp, log), so the exact result of the real operation on any points of the operands lies in the
/// returned interval. Division by an interval that contains 0 gives (−∞, ∞).
///
/// `IntervalDual` is a value interval plus a gradient of intervals (forward-mode automatic
/// differentiation evaluated in interval arithmetic): evaluating a function f on IntervalDual
/// seeds over a box X gives an interval enclosure of f(X) and of every partial derivative of f
/// over X (the interval extension of the chain rule). That is what the generic Jacobian enclosure
/// of SPEC §3.2 needs. Both types are Eigen scalars (NumTraits below), so the templated models
/// and DiscreteModel::step run on them unchanged.
#include <cmath>
#include <cstddef>
#include <iosfwd>
#include <limits>
#include <new>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

namespace tubewalk::core {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;

  Interval() = default;
  /// The degenerate interval [v, v] (exact: v is representable). Implicit so that models can
  /// write S(2.0) and mix constants.
  Interval(double v) : lo(v), hi(v) {}  // NOLINT(google-explicit-constructor)
  Interval(double l, double h) : lo(l), hi(h) {}

  [[nodiscard]] double mid() const { return 0.5 * (lo + hi); }
  [[nodiscard]] double width() const { return hi - lo; }
  [[nodiscard]] bool contains(double v) const { return lo <= v && v <= hi; }
  [[nodiscard]] bool contains(const Interval& o) const { return lo <= o.lo && o.hi <= hi; }
  [[nodiscard]] bool degenerate() const { return lo == hi; }
  /// Smallest interval containing both.
  [[nodiscard]] static Interval hull(const Interval& a, const Interval& b);

  Interval& operator+=(const Interval& o);
  Interval& operator-=(const Interval& o);
  Interval& operator*=(const Interval& o);
  Interval& operator/=(const Interval& o);
};

[[nodiscard]] Interval operator+(const Interval& a, const Interval& b);
[[nodiscard]] Interval operator-(const Interval& a, const Interval& b);
[[nodiscard]] Interval operator*(const Interval& a, const Interval& b);
[[nodiscard]] Interval operator/(const Interval& a, const Interval& b);
[[nodiscard]] Interval operator-(const Interval& a);
[[nodiscard]] inline Interval operator+(const Interval& a) { return a; }
[[nodiscard]] Interval sin(const Interval& a);
[[nodiscard]] Interval cos(const Interval& a);
[[nodiscard]] Interval sqrt(const Interval& a);  ///< of the non-negative part; throws if hi < 0
[[nodiscard]] Interval sqr(const Interval& a);   ///< tight square (non-negative)
[[nodiscard]] Interval abs(const Interval& a);
[[nodiscard]] Interval tan(const Interval& a);   ///< (−∞, ∞) when a contains a pole π/2 + kπ
[[nodiscard]] Interval exp(const Interval& a);
[[nodiscard]] Interval log(const Interval& a);   ///< of the positive part; throws if hi ≤ 0
[[nodiscard]] Interval pow(const Interval& a, int k);  ///< integer power (tight for even k)
[[nodiscard]] Interval min(const Interval& a, const Interval& b);
[[nodiscard]] Interval max(const Interval& a, const Interval& b);
[[nodiscard]] bool operator==(const Interval& a, const Interval& b);
std::ostream& operator<<(std::ostream& os, const Interval& a);

/// Interval storage for the derivatives of IntervalDual and IntervalHessian: up to N entries in
/// the object itself, more on the heap (decision 176). The hot temporaries of a forward pass
/// (every sub-expression of DiscreteModel::step) then never allocate. The interface is the part of
/// std::vector<Interval> the forward modes and their callers use; a copy copies the used entries
/// only. resize() value-initialises new entries ([0, 0], as std::vector); resizeForOverwrite()
/// leaves them unspecified, for a caller that writes every entry before reading any.
template <std::size_t N>
class IntervalBuffer {
 public:
  IntervalBuffer() = default;
  IntervalBuffer(std::size_t n, const Interval& value) { assign(n, value); }
  IntervalBuffer(const IntervalBuffer& o) { copyFrom(o); }
  IntervalBuffer(IntervalBuffer&& o) noexcept { moveFrom(o); }
  IntervalBuffer& operator=(const IntervalBuffer& o) {
    if (this != &o) copyFrom(o);
    return *this;
  }
  IntervalBuffer& operator=(IntervalBuffer&& o) noexcept {
    if (this != &o) {
      release();
      moveFrom(o);
    }
    return *this;
  }
  ~IntervalBuffer() { release(); }

  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] Interval* data() { return heap_ != nullptr ? heap_ : local(); }
  [[nodiscard]] const Interval* data() const { return heap_ != nullptr ? heap_ : local(); }
  [[nodiscard]] Interval& operator[](std::size_t i) { return data()[i]; }
  [[nodiscard]] const Interval& operator[](std::size_t i) const { return data()[i]; }
  [[nodiscard]] Interval& at(std::size_t i) {
    if (i >= size_) throw std::out_of_range("IntervalBuffer::at");
    return data()[i];
  }
  [[nodiscard]] const Interval& at(std::size_t i) const {
    if (i >= size_) throw std::out_of_range("IntervalBuffer::at");
    return data()[i];
  }
  [[nodiscard]] Interval* begin() { return data(); }
  [[nodiscard]] Interval* end() { return data() + size_; }
  [[nodiscard]] const Interval* begin() const { return data(); }
  [[nodiscard]] const Interval* end() const { return data() + size_; }

  /// n entries; the first min(size, n) kept, new ones unspecified.
  void resizeForOverwrite(std::size_t n) {
    if (n > capacity()) grow(n);
    size_ = n;
  }
  /// n entries; the first min(size, n) kept, new ones [0, 0].
  void resize(std::size_t n) {
    const std::size_t old = size_;
    resizeForOverwrite(n);
    for (std::size_t i = old; i < n; ++i) data()[i] = Interval();
  }
  void assign(std::size_t n, const Interval& value) {
    const Interval v = value;  // value may be an entry of this buffer
    resizeForOverwrite(n);
    for (std::size_t i = 0; i < n; ++i) data()[i] = v;
  }
  void clear() { size_ = 0; }

  friend bool operator==(const IntervalBuffer& a, const IntervalBuffer& b) {
    if (a.size_ != b.size_) return false;
    for (std::size_t i = 0; i < a.size_; ++i)
      if (!(a[i].lo == b[i].lo && a[i].hi == b[i].hi)) return false;
    return true;
  }

 private:
  [[nodiscard]] std::size_t capacity() const { return heap_ != nullptr ? heap_capacity_ : N; }
  // The inline entries live in raw bytes (an array of std::byte creates the Interval objects
  // implicitly, C++20): an Interval array member would zero its 2N doubles in every constructor.
  [[nodiscard]] Interval* local() { return std::launder(reinterpret_cast<Interval*>(local_)); }
  [[nodiscard]] const Interval* local() const { return std::launder(reinterpret_cast<const Interval*>(local_)); }
  void grow(std::size_t n) {
    auto* p = new Interval[n];
    const Interval* src = data();
    for (std::size_t i = 0; i < size_; ++i) p[i] = src[i];
    delete[] heap_;
    heap_ = p;
    heap_capacity_ = n;
  }
  void copyFrom(const IntervalBuffer& o) {
    resizeForOverwrite(o.size_);
    Interval* dst = data();
    const Interval* src = o.data();
    for (std::size_t i = 0; i < o.size_; ++i) dst[i] = src[i];
  }
  /// Takes o's heap block, or copies its inline entries; o is left empty. *this holds no block.
  void moveFrom(IntervalBuffer& o) noexcept {
    if (o.heap_ != nullptr) {
      heap_ = o.heap_;
      heap_capacity_ = o.heap_capacity_;
      o.heap_ = nullptr;
      o.heap_capacity_ = 0;
    } else {
      Interval* dst = local();
      const Interval* src = o.local();
      for (std::size_t i = 0; i < o.size_; ++i) dst[i] = src[i];
    }
    size_ = o.size_;
    o.size_ = 0;
  }
  void release() {
    delete[] heap_;
    heap_ = nullptr;
    heap_capacity_ = 0;
    size_ = 0;
  }

  std::size_t size_ = 0;
  std::size_t heap_capacity_ = 0;
  Interval* heap_ = nullptr;
  alignas(Interval) std::byte local_[N * sizeof(Interval)];
};

/// Inline capacities: q ≤ 8 variables (the Crazyflie's six states and two inputs) never allocate.
inline constexpr std::size_t kInlineGradient = 8;
using GradientBuffer = IntervalBuffer<kInlineGradient>;
using HessianBuffer = IntervalBuffer<kInlineGradient * (kInlineGradient + 1) / 2>;  ///< the upper triangle

/// Interval value with an interval gradient (size fixed at seeding; empty = constant).
struct IntervalDual {
  Interval v;
  GradientBuffer d;

  IntervalDual() = default;
  IntervalDual(double c) : v(c) {}  // NOLINT(google-explicit-constructor)
  IntervalDual(Interval c) : v(c) {}  // NOLINT(google-explicit-constructor)
  /// Independent variable number `index` of `size`, ranging over `value`.
  IntervalDual(Interval value, int size, int index);

  IntervalDual& operator+=(const IntervalDual& o);
  IntervalDual& operator-=(const IntervalDual& o);
  IntervalDual& operator*=(const IntervalDual& o);
  IntervalDual& operator/=(const IntervalDual& o);
};

[[nodiscard]] IntervalDual operator+(const IntervalDual& a, const IntervalDual& b);
[[nodiscard]] IntervalDual operator-(const IntervalDual& a, const IntervalDual& b);
[[nodiscard]] IntervalDual operator*(const IntervalDual& a, const IntervalDual& b);
[[nodiscard]] IntervalDual operator/(const IntervalDual& a, const IntervalDual& b);
[[nodiscard]] IntervalDual operator-(const IntervalDual& a);
[[nodiscard]] inline IntervalDual operator+(const IntervalDual& a) { return a; }
[[nodiscard]] IntervalDual sin(const IntervalDual& a);
[[nodiscard]] IntervalDual cos(const IntervalDual& a);
[[nodiscard]] IntervalDual sqrt(const IntervalDual& a);
[[nodiscard]] IntervalDual tan(const IntervalDual& a);
[[nodiscard]] IntervalDual exp(const IntervalDual& a);
[[nodiscard]] IntervalDual log(const IntervalDual& a);
[[nodiscard]] IntervalDual pow(const IntervalDual& a, int k);
/// |a|; where the value interval contains 0 the gradient is the hull of ±a' (every Clarke
/// derivative of |·| lies in [−1, 1]).
[[nodiscard]] IntervalDual abs(const IntervalDual& a);
/// min/max: the gradient of the operand that is certainly smaller/larger, else the hull of both.
[[nodiscard]] IntervalDual min(const IntervalDual& a, const IntervalDual& b);
[[nodiscard]] IntervalDual max(const IntervalDual& a, const IntervalDual& b);
[[nodiscard]] bool operator==(const IntervalDual& a, const IntervalDual& b);

/// Interval value with an interval gradient and an interval Hessian (second-order forward mode
/// over intervals): evaluating f on IntervalHessian seeds over a box X encloses f(X), every ∂f/∂ξ_i
/// and every ∂²f/∂ξ_i∂ξ_j over X (chain rule (f∘g)'' = f'(g) g'' + f''(g) g' g'ᵀ in interval
/// arithmetic). The second-order W bounds (design/src/second_order_w.cpp) use it. Where a function
/// has no second derivative on the box (|·|, min, max at their kinks) every Hessian entry is
/// (−∞, ∞): the bound that uses it is then infinite, never wrong.
struct IntervalHessian {
  Interval v;
  GradientBuffer d;  ///< gradient, size q (empty: a constant)
  /// Hessian, symmetric: its upper triangle row by row, q(q + 1)/2 entries (0,0), (0,1), …,
  /// (0,q−1), (1,1), … (decision 183; empty: a constant). Entry (i, j), i ≤ j: triIndex(q, i, j).
  HessianBuffer h;

  IntervalHessian() = default;
  IntervalHessian(double c) : v(c) {}  // NOLINT(google-explicit-constructor)
  IntervalHessian(Interval c) : v(c) {}  // NOLINT(google-explicit-constructor)
  /// Independent variable number `index` of `size`, ranging over `value`.
  IntervalHessian(Interval value, int size, int index);
  [[nodiscard]] std::size_t size() const { return d.size(); }
  /// Position of entry (i, j), i ≤ j, of a q × q upper triangle stored row by row.
  [[nodiscard]] static constexpr std::size_t triIndex(std::size_t q, std::size_t i, std::size_t j) {
    return i * (2 * q - i - 1) / 2 + j;
  }
  /// Entries of the stored triangle for q variables.
  [[nodiscard]] static constexpr std::size_t triSize(std::size_t q) { return q * (q + 1) / 2; }
  /// ∂²/∂ξ_i∂ξ_j (0 for a constant).
  [[nodiscard]] Interval hess(std::size_t i, std::size_t j) const {
    if (h.empty()) return Interval(0.0);
    return i <= j ? h[triIndex(d.size(), i, j)] : h[triIndex(d.size(), j, i)];
  }

  IntervalHessian& operator+=(const IntervalHessian& o);
  IntervalHessian& operator-=(const IntervalHessian& o);
  IntervalHessian& operator*=(const IntervalHessian& o);
  IntervalHessian& operator/=(const IntervalHessian& o);
};

[[nodiscard]] IntervalHessian operator+(const IntervalHessian& a, const IntervalHessian& b);
[[nodiscard]] IntervalHessian operator-(const IntervalHessian& a, const IntervalHessian& b);
[[nodiscard]] IntervalHessian operator*(const IntervalHessian& a, const IntervalHessian& b);
[[nodiscard]] IntervalHessian operator/(const IntervalHessian& a, const IntervalHessian& b);
[[nodiscard]] IntervalHessian operator-(const IntervalHessian& a);
[[nodiscard]] inline IntervalHessian operator+(const IntervalHessian& a) { return a; }
[[nodiscard]] IntervalHessian sin(const IntervalHessian& a);
[[nodiscard]] IntervalHessian cos(const IntervalHessian& a);
[[nodiscard]] IntervalHessian sqrt(const IntervalHessian& a);
[[nodiscard]] IntervalHessian tan(const IntervalHessian& a);
[[nodiscard]] IntervalHessian exp(const IntervalHessian& a);
[[nodiscard]] IntervalHessian log(const IntervalHessian& a);
[[nodiscard]] IntervalHessian pow(const IntervalHessian& a, int k);
[[nodiscard]] IntervalHessian abs(const IntervalHessian& a);
[[nodiscard]] IntervalHessian min(const IntervalHessian& a, const IntervalHessian& b);
[[nodiscard]] IntervalHessian max(const IntervalHessian& a, const IntervalHessian& b);
[[nodiscard]] bool operator==(const IntervalHessian& a, const IntervalHessian& b);

}  // namespace tubewalk::core

namespace Eigen {
template <>
struct NumTraits<tubewalk::core::Interval> : GenericNumTraits<double> {
  using Real = tubewalk::core::Interval;
  using NonInteger = tubewalk::core::Interval;
  using Nested = tubewalk::core::Interval;
  using Literal = tubewalk::core::Interval;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 2, AddCost = 4, MulCost = 16 };
};
template <>
struct NumTraits<tubewalk::core::IntervalDual> : GenericNumTraits<double> {
  using Real = tubewalk::core::IntervalDual;
  using NonInteger = tubewalk::core::IntervalDual;
  using Nested = tubewalk::core::IntervalDual;
  using Literal = tubewalk::core::IntervalDual;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 8, AddCost = 32, MulCost = 64 };
};
template <>
struct NumTraits<tubewalk::core::IntervalHessian> : GenericNumTraits<double> {
  using Real = tubewalk::core::IntervalHessian;
  using NonInteger = tubewalk::core::IntervalHessian;
  using Nested = tubewalk::core::IntervalHessian;
  using Literal = tubewalk::core::IntervalHessian;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 64, AddCost = 256, MulCost = 1024 };
};
}  // namespace Eigen
