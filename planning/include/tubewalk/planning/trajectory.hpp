#pragma once
/// @file trajectory.hpp
/// A sampled state/input trajectory with uniform step: x(0..N), u(0..N), where u(N) is the
/// steady-state input held at the end (so a trajectory with N intervals has N + 1 samples).
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::planning {

struct Trajectory {
  double step = 0.04;       ///< time between samples (s)
  std::vector<VectorXd> x;  ///< N + 1 states (n each)
  std::vector<VectorXd> u;  ///< N + 1 inputs (m each); u.back() is the end's steady input

  [[nodiscard]] int intervals() const { return x.empty() ? 0 : static_cast<int>(x.size()) - 1; }
  [[nodiscard]] double duration() const { return step * intervals(); }
  /// Linear interpolation at normalised time s ∈ [0, 1] (0 = first sample, 1 = last).
  [[nodiscard]] VectorXd stateAt(double s) const;
  [[nodiscard]] VectorXd inputAt(double s) const;
};

}  // namespace tubewalk::planning
