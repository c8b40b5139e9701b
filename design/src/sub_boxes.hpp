#pragma once
/// @file sub_boxes.hpp
/// The sub-box grids of the interval W proofs (design/src/discretization_error.cpp, rpi.cpp's
/// local model-mismatch bound): a split count per coordinate of a reference box, capped, and the
/// s-th sub-box of the grid. Internal to the design library.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::design::detail {

/// Split counts of [lo, hi] per coordinate: a coordinate c with hi > lo that `depends(c)` (the
/// caller's enclosure changes when c is fixed at its centre) gets ceil((hi − lo) / width(c))
/// pieces, every other one 1; then the largest count is halved until at most `max_boxes`
/// sub-boxes remain.
template <class Depends, class Width>
std::vector<int> splitPieces(const VectorXd& lo, const VectorXd& hi, int max_boxes, const Depends& depends,
                             const Width& width) {
  const Index q = lo.size();
  std::vector<int> pieces(static_cast<std::size_t>(q), 1);
  for (Index c = 0; c < q; ++c) {
    if (!(hi[c] > lo[c]) || !depends(c)) continue;
    // The count in double, capped at INT_MAX before the cast (decision 184: a zero deviation gives
    // the width 1e-12 / 4 and counts beyond int, whose cast was undefined); the halving below
    // brings it under max_boxes as before.
    const double count = std::ceil((hi[c] - lo[c]) / width(c));
    const double cap = static_cast<double>(std::numeric_limits<int>::max());
    pieces[static_cast<std::size_t>(c)] = std::max(1, count < cap ? static_cast<int>(count) : std::numeric_limits<int>::max());
  }
  auto total = [&]() {
    double t = 1.0;
    for (int p : pieces) t *= p;
    return t;
  };
  while (total() > max_boxes) {
    auto it = std::max_element(pieces.begin(), pieces.end());
    *it = std::max(1, *it / 2);
  }
  return pieces;
}

/// a·b for the interval-times-box sums of the W bounds, with 0·(±∞) = 0: an unbounded enclosure
/// entry times an exactly-zero deviation end contributes nothing (the deviation is 0 there), where
/// IEEE gives NaN (decision 184). Finite products are the plain ones, bit for bit.
inline double boundProduct(double a, double b) {
  if (std::isfinite(a) && std::isfinite(b)) return a * b;
  return a == 0.0 || b == 0.0 ? 0.0 : a * b;
}

/// acc = min(acc, v) / max(acc, v) over the sub-boxes of a W bound, a NaN end making the hull
/// unbounded (−∞ / +∞: it bounds nothing) where std::min/max would drop it (decision 184).
inline void hullLower(double& acc, double v) { acc = v == v ? std::min(acc, v) : -std::numeric_limits<double>::infinity(); }
inline void hullUpper(double& acc, double v) { acc = v == v ? std::max(acc, v) : std::numeric_limits<double>::infinity(); }

/// Number of sub-boxes of the grid.
inline long boxCount(const std::vector<int>& pieces) {
  long t = 1;
  for (int p : pieces) t *= p;
  return t;
}

/// Sub-box number s of the grid `pieces` over [lo, hi] (first coordinate fastest); the last
/// piece of each coordinate ends exactly at hi.
inline void subBox(long s, const std::vector<int>& pieces, const VectorXd& lo, const VectorXd& hi, VectorXd& a,
                   VectorXd& b) {
  const Index q = lo.size();
  a.resize(q);
  b.resize(q);
  long r = s;
  for (Index c = 0; c < q; ++c) {
    const int p = pieces[static_cast<std::size_t>(c)];
    const int k = static_cast<int>(r % p);
    r /= p;
    const double w = (hi[c] - lo[c]) / p;
    a[c] = k == 0 ? lo[c] : lo[c] + k * w;
    b[c] = k + 1 == p ? hi[c] : lo[c] + (k + 1) * w;
  }
}

}  // namespace tubewalk::design::detail
