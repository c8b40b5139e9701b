#include "tubewalk/planning/obstacles.hpp"

#include <algorithm>
#include <cmath>

namespace tubewalk::planning {

double Obstacle::distance(double px, double pz) const {
  if (shape == Shape::kCircle) return std::hypot(px - cx, pz - cz) - radius;
  const double dx = std::abs(px - cx) - hx;
  const double dz = std::abs(pz - cz) - hz;
  if (dx <= 0.0 && dz <= 0.0) return std::max(dx, dz);  // inside: minus distance to nearest face
  return std::hypot(std::max(dx, 0.0), std::max(dz, 0.0));
}

}  // namespace tubewalk::planning
