#include "tubewalk/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace tubewalk::planning {
namespace {
/// Interpolates over the first `count` entries of v.
VectorXd interpolate(const std::vector<VectorXd>& v, std::size_t count, double s) {
  if (count == 0) return {};
  if (count == 1) return v.front();
  const double pos = std::clamp(s, 0.0, 1.0) * static_cast<double>(count - 1);
  const auto i = std::min(static_cast<std::size_t>(std::floor(pos)), count - 2);
  const double a = pos - static_cast<double>(i);
  return (1.0 - a) * v[i] + a * v[i + 1];
}
}  // namespace

VectorXd Trajectory::stateAt(double s) const { return interpolate(x, x.size(), s); }
VectorXd Trajectory::inputAt(double s) const {
  // The last input is the steady input held after the end: interpolate over u_0..u_{N-1}.
  if (u.size() <= 1) return u.empty() ? VectorXd() : u.front();
  return interpolate(u, u.size() - 1, s);
}

}  // namespace tubewalk::planning
