#pragma once
/// @file obstacles.hpp
/// Obstacles in the x–z plane (SPEC §7): circles and axis-aligned boxes, with a clearance margin.
#include <cmath>
#include <string>

#include "tubewalk/core/types.hpp"

namespace tubewalk::planning {

/// One obstacle in the vertical x–z plane (metres).
struct Obstacle {
  enum class Shape { kCircle, kBox };
  Shape shape = Shape::kCircle;
  std::string name;
  double cx = 0.0, cz = 0.0;  ///< centre (m)
  double radius = 0.0;        ///< circle radius (m), > 0
  double hx = 0.0, hz = 0.0;  ///< box half-widths along x and z (m), > 0

  /// Euclidean distance from (px, pz) to the obstacle; negative inside (circle: exact signed
  /// distance; box: exact outside, minus the distance to the nearest face inside).
  [[nodiscard]] double distance(double px, double pz) const;
  /// The point clears the obstacle inflated by `margin`: distance ≥ margin.
  [[nodiscard]] bool clears(double px, double pz, double margin) const { return distance(px, pz) >= margin; }

  /// Smooth constraint c(p) ≥ 0 used by the optimiser, implying clearance by `margin`:
  ///   circle: (p − c)ᵀ(p − c) − (r + margin)² ≥ 0
  ///   box:    Σ_i ((p_i − c_i)/(h_i + margin))^kBoxPower − 2 ≥ 0, which implies
  ///           max_i |p_i − c_i|/(h_i + margin) ≥ 1 (outside the inflated box): the p-norm ball
  ///           of radius 2^{1/p} contains the unit ∞-ball.
  /// For a box it is conservative near the corners only.
  template <class S>
  [[nodiscard]] S smoothConstraint(const S& px, const S& pz, double margin) const {
    if (shape == Shape::kCircle) {
      const S dx = px - S(cx), dz = pz - S(cz);
      const double r = radius + margin;
      return dx * dx + dz * dz - S(r * r);
    }
    const S ax = (px - S(cx)) / S(hx + margin);
    const S az = (pz - S(cz)) / S(hz + margin);
    S ax2 = ax * ax, az2 = az * az;
    S sx = ax2 * ax2, sz = az2 * az2;  // power 4
    return sx + sz - S(2.0);
  }
  /// Diagonal of the Hessian of smoothConstraint in (px, pz) (its off-diagonal is zero).
  [[nodiscard]] Eigen::Vector2d smoothHessianDiagonal(double px, double pz, double margin) const {
    if (shape == Shape::kCircle) return {2.0, 2.0};
    const double sx = hx + margin, sz = hz + margin;
    const double ax = (px - cx) / sx, az = (pz - cz) / sz;
    return {12.0 * ax * ax / (sx * sx), 12.0 * az * az / (sz * sz)};
  }
  static constexpr int kBoxPower = 4;
};

}  // namespace tubewalk::planning
