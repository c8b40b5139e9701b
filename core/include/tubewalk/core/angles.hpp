#pragma once
/// @file angles.hpp
/// Coordinates on the circle S¹: wrapping into (−π, π] wherever differences are formed.
#include <cmath>
#include <numbers>
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

/// Wraps an angle into (−π, π].
template <class S>
[[nodiscard]] S wrapAngle(S a) noexcept {
  using std::floor;
  const S two_pi = S(2.0 * std::numbers::pi);
  const S pi = S(std::numbers::pi);
  S w = a - two_pi * floor((a + pi) / two_pi);  // in [−π, π)
  if (w <= -pi) w += two_pi;                    // map −π to +π
  return w;
}

/// Error x − x_ref with the coordinates flagged in `is_angle` wrapped into (−π, π].
/// @param x, x_ref  size n; @param is_angle size n (true = S¹ coordinate); @param err out, size n
template <class S>
void wrappedError(const Eigen::Ref<const VectorX<S>>& x, const Eigen::Ref<const VectorX<S>>& x_ref,
                  const std::vector<bool>& is_angle, Eigen::Ref<VectorX<S>> err) noexcept {
  err = x - x_ref;
  for (Index i = 0; i < err.size(); ++i) {
    if (static_cast<std::size_t>(i) < is_angle.size() && is_angle[static_cast<std::size_t>(i)]) err[i] = wrapAngle(err[i]);
  }
}

}  // namespace tubewalk::core
