#pragma once
/// @file sets.hpp
/// Boxes and H-polytopes {x : H x ≤ h} with support functions h_S(d) = max_{x∈S} dᵀx.
#include <string>

#include "tubewalk/core/lp.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

/// Axis-aligned box {lower ≤ x ≤ upper}.
struct Box {
  VectorXd lower;
  VectorXd upper;

  Box() = default;
  Box(VectorXd lo, VectorXd up);
  /// Symmetric box {|x_i| ≤ r_i}.
  static Box symmetric(const VectorXd& radius);

  [[nodiscard]] Index dim() const { return lower.size(); }
  [[nodiscard]] bool empty() const;  ///< some lower_i > upper_i
  [[nodiscard]] VectorXd center() const { return 0.5 * (lower + upper); }
  [[nodiscard]] VectorXd width() const { return upper - lower; }
  [[nodiscard]] bool contains(const VectorXd& x, double tol = 0.0) const;
  /// h(d) = Σ max(d_i l_i, d_i u_i), exact.
  [[nodiscard]] double support(const VectorXd& d) const;
  /// Minkowski sum with another box.
  [[nodiscard]] Box operator+(const Box& o) const;
  /// Corner number `k` (bit i of k picks upper_i), k < 2^dim.
  [[nodiscard]] VectorXd vertex(unsigned long long k) const;
};

/// H-polytope {x : H x ≤ h}, H: r×n, h: r.
struct HPolytope {
  MatrixXd H;
  VectorXd h;

  HPolytope() = default;
  HPolytope(MatrixXd H_, VectorXd h_);
  static HPolytope fromBox(const Box& b);

  [[nodiscard]] Index dim() const { return H.cols(); }
  [[nodiscard]] Index rows() const { return H.rows(); }
  [[nodiscard]] bool contains(const VectorXd& x, double tol = 0.0) const;
  /// Support function by LP. status != kOptimal means empty (kInfeasible) or unbounded.
  [[nodiscard]] LpResult support(const VectorXd& d, LpSolver& lp) const;
  /// Tightest bounding box by 2n LPs; throws std::runtime_error when empty or unbounded.
  [[nodiscard]] Box boundingBox(LpSolver& lp) const;
};

}  // namespace tubewalk::core
