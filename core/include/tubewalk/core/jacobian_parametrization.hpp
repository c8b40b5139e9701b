#pragma once
/// @file jacobian_parametrization.hpp
/// A model-supplied affine parametrisation of the continuous-time Jacobians (SPEC §3.1):
///   ∂F/∂x (x, u) = A_0 + Σ_l θ_l(x, u) A_l,    ∂F/∂u (x, u) = B_0 + Σ_l θ_l(x, u) B_l,
/// with sound enclosures of the parameter vector θ over a box of (x, u). Parameters are grouped;
/// each group's joint range is enclosed by the convex hull of its vertices (an interval for one
/// parameter, a polygon for a correlated pair such as (cos θ, sin θ)). The Cartesian product of
/// the group vertices, mapped through the affine map, gives vertices of a polytope of Jacobians
/// that contains every Jacobian over the box.
///
/// The design module uses it for the explicit Euler map with one sub-step, where the discrete
/// Jacobians A = I + T_s ∂F/∂x, B = T_s ∂F/∂u are affine in θ as well.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tubewalk/core/interval.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

/// Parameters `indices` jointly lie in conv(vertices); each vertex has indices.size() entries.
/// Groups have one or two parameters.
struct ParameterGroup {
  std::vector<int> indices;
  std::vector<VectorXd> vertices;
  std::string description;  ///< e.g. "(cos θ, sin θ): arc polygon, 4 vertices"
};

struct ParameterEnclosureOptions {
  bool joint = true;                          ///< polygons for correlated pairs; false: boxes
  double max_piece = std::numbers::pi / 6.0;  ///< max arc piece of the (cos, sin) polygon, rad, (0, π/2]
  int disk_sides = 8;                         ///< sides of the polygon circumscribing a disk, ≥ 4
  /// A refinement that costs vertices (the disk ∩ box polygon instead of the box, the arc polygon
  /// clipped by its interval box instead of the bare arc polygon) is used only if it removes at
  /// least this fraction of the area, in [0, 1]; 0 always refines, 1 never.
  double min_area_gain = 0.3;
};

struct AffineJacobianParametrization {
  std::vector<std::string> names;  ///< one per parameter
  MatrixXd A0;                     ///< n×n
  MatrixXd B0;                     ///< n×m
  std::vector<MatrixXd> A;         ///< p matrices n×n
  std::vector<MatrixXd> B;         ///< p matrices n×m
  /// θ(x, u), size p.
  std::function<VectorXd(const VectorXd& x, const VectorXd& u)> evaluate;
  /// Sound enclosure of θ over the box (states × inputs); every parameter in exactly one group.
  std::function<std::vector<ParameterGroup>(const Box& states, const Box& inputs, const ParameterEnclosureOptions&)>
      enclose;

  [[nodiscard]] int count() const { return static_cast<int>(names.size()); }
  /// Continuous Jacobians at parameter θ.
  void jacobians(const VectorXd& theta, MatrixXd& Ac, MatrixXd& Bc) const {
    Ac = A0;
    Bc = B0;
    for (int l = 0; l < count(); ++l) {
      Ac += theta[l] * A[static_cast<std::size_t>(l)];
      Bc += theta[l] * B[static_cast<std::size_t>(l)];
    }
  }
};

namespace geometry {

/// Relative inflation applied to polygon enclosures to absorb rounding of their vertices.
inline constexpr double kPolygonInflation = 1e-12;

/// Scales a polygon about its vertex centroid by (1 + rel) and adds `abs` outward.
inline std::vector<Eigen::Vector2d> inflate(std::vector<Eigen::Vector2d> poly, double rel = kPolygonInflation,
                                            double abs_margin = 1e-15) {
  if (poly.empty()) return poly;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : poly) c += p;
  c /= static_cast<double>(poly.size());
  for (auto& p : poly) {
    Eigen::Vector2d d = p - c;
    const double nd = d.norm();
    p = c + d * (1.0 + rel) + (nd > 0 ? Eigen::Vector2d(d / nd * abs_margin) : Eigen::Vector2d::Zero());
  }
  return poly;
}

/// Polygon enclosing {(cos t, sin t) : t ∈ [a, b]}: the arc is split into k equal pieces of at
/// most `max_piece`; vertices are the two arc end points and the k intersections of the tangents
/// at consecutive piece ends (the interior piece ends lie on the segments between them). The
/// arc lies inside every tangent half-plane and the chord closes the polygon, so the polygon
/// contains the arc's convex hull. An arc of 2π or more gives a circumscribed 2π/max_piece-gon.
inline std::vector<Eigen::Vector2d> arcPolygon(double a, double b, double max_piece) {
  const double two_pi = 2.0 * std::numbers::pi;
  std::vector<Eigen::Vector2d> poly;
  // Extend slightly so that rounding of the end points cannot cut the true arc.
  a -= 1e-9;
  b += 1e-9;
  const bool full = b - a >= two_pi;
  if (full) {
    a = 0.0;
    b = two_pi;
  }
  const int k = std::max(1, static_cast<int>(std::ceil((b - a) / max_piece - 1e-12)));
  const double h = (b - a) / k;
  const double r = 1.0 / std::cos(0.5 * h);
  if (!full) poly.emplace_back(std::cos(a), std::sin(a));
  for (int i = 0; i < k; ++i) {
    const double t = a + (i + 0.5) * h;
    poly.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  if (!full) poly.emplace_back(std::cos(b), std::sin(b));
  // Radial inflation covers the rounding of cos/sin/r.
  for (auto& p : poly) p *= 1.0 + kPolygonInflation;
  return poly;
}

/// Clips a convex polygon by the half-plane {p : nᵀp ≤ c} (Sutherland–Hodgman).
inline std::vector<Eigen::Vector2d> clip(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& n, double c) {
  std::vector<Eigen::Vector2d> out;
  const std::size_t N = poly.size();
  for (std::size_t i = 0; i < N; ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % N];
    const double fp = n.dot(p) - c, fq = n.dot(q) - c;
    if (fp <= 0) out.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
      const double t = fp / (fp - fq);
      out.push_back(p + t * (q - p));
    }
  }
  return out;
}

/// Clips a polygon by the box x × y (both sound enclosures: the intersection is one too). A side
/// is clipped only where the polygon crosses it by more than `slack`, so that near-touching sides
/// add no near-duplicate vertices (the polygon may then exceed the box by at most `slack`).
inline std::vector<Eigen::Vector2d> clipToBox(std::vector<Eigen::Vector2d> poly, const Interval& x, const Interval& y,
                                              double slack = 1e-9) {
  auto side = [&](const Eigen::Vector2d& n, double c) {
    double worst = -std::numeric_limits<double>::infinity();
    for (const auto& p : poly) worst = std::max(worst, n.dot(p) - c);
    if (worst > slack) poly = clip(poly, n, c);
  };
  side(Eigen::Vector2d(1, 0), x.hi);
  side(Eigen::Vector2d(-1, 0), -x.lo);
  side(Eigen::Vector2d(0, 1), y.hi);
  side(Eigen::Vector2d(0, -1), -y.lo);
  if (poly.empty()) poly = {{x.lo, y.lo}, {x.hi, y.lo}, {x.hi, y.hi}, {x.lo, y.hi}};
  return poly;
}

/// Polygon enclosing the disk of `radius` about 0 intersected with the box x × y: a regular
/// `sides`-gon circumscribing the disk (inflated), clipped by the box.
inline std::vector<Eigen::Vector2d> diskBoxPolygon(double radius, const Interval& x, const Interval& y, int sides) {
  std::vector<Eigen::Vector2d> poly;
  const double R = radius / std::cos(std::numbers::pi / sides) * (1.0 + kPolygonInflation) + 1e-15;
  for (int i = 0; i < sides; ++i) {
    const double t = 2.0 * std::numbers::pi * (i + 0.5) / sides;
    poly.emplace_back(R * std::cos(t), R * std::sin(t));
  }
  return clipToBox(poly, x, y);  // the disk polygon was inflated; the box is outward-rounded
}

/// Convex hull (counter-clockwise, no collinear points) of a point set; Andrew's monotone chain.
inline std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// Area of the convex hull of a point set (shoelace formula).
inline double hullArea(const std::vector<Eigen::Vector2d>& pts) {
  const auto h = convexHull(pts);
  double a = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& p = h[i];
    const auto& q = h[(i + 1) % h.size()];
    a += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * std::abs(a);
}

/// Signed distance-like violation of p against the convex polygon conv(vertices): ≤ 0 inside.
/// Returns the largest normalised edge-function value (the Euclidean distance to the nearest
/// violated edge line).
inline double polygonViolation(const std::vector<Eigen::Vector2d>& vertices, const Eigen::Vector2d& p) {
  const auto h = convexHull(vertices);
  if (h.size() < 3) {  // degenerate: segment or point
    if (h.size() == 1) return (p - h[0]).norm();
    const Eigen::Vector2d d = h[1] - h[0];
    const double t = std::clamp((p - h[0]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (p - (h[0] + t * d)).norm();
  }
  double worst = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
    const Eigen::Vector2d n(e.y(), -e.x());  // outward for a counter-clockwise hull
    worst = std::max(worst, n.dot(p - h[i]) / n.norm());
  }
  return worst;
}

}  // namespace geometry
}  // namespace tubewalk::core
