#include "tubewalk/core/crazyflie.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::core {

CrazyflieLongitudinal::CrazyflieLongitudinal(Parameters p) : p_(p) {
  if (!(p_.mass > 0.0)) throw InputError("model.parameters.mass", std::to_string(p_.mass), "must be > 0");
  if (!(p_.gravity > 0.0)) throw InputError("model.parameters.gravity", std::to_string(p_.gravity), "must be > 0");
  states_ = {{"x", "m", false},   {"z", "m", false},    {"theta", "rad", true},
             {"v_f", "m/s", false}, {"v_u", "m/s", false}, {"iz", "m*s", false}};
  inputs_ = {{"T", "N", false}, {"omega", "rad/s", false}};
}

std::map<std::string, double> CrazyflieLongitudinal::parameters() const {
  return {{"mass", p_.mass}, {"gravity", p_.gravity}, {"coriolis", p_.coriolis ? 1.0 : 0.0}};
}

std::optional<VectorXd> CrazyflieLongitudinal::steadyStateInput(const VectorXd& x) const {
  // At rest (v = 0) only θ = 0 balances gravity with body-up thrust. ∫z integrates z, so hover
  // is steady in every state but ∫z unless z = 0 (altitudes are relative to the hover altitude).
  if (x.size() != 6) return std::nullopt;
  const double tol = 1e-12;
  if (std::abs(x[kVf]) > tol || std::abs(x[kVu]) > tol) return std::nullopt;
  if (std::abs(wrapAngle(x[kTheta])) > 1e-9) return std::nullopt;
  VectorXd u(2);
  u << hoverThrust(), 0.0;
  return u;
}

}  // namespace tubewalk::core

namespace tubewalk::core {

std::optional<AffineJacobianParametrization> CrazyflieLongitudinal::affineJacobian() const {
  const bool cor = p_.coriolis;
  const double g = p_.gravity;
  AffineJacobianParametrization j;
  j.names = {"cos(theta)", "sin(theta)", "-v_f sin(theta) + v_u cos(theta)", "-v_f cos(theta) - v_u sin(theta)"};
  if (cor) {
    j.names.emplace_back("omega");
    j.names.emplace_back("v_f");
    j.names.emplace_back("v_u");
  }
  const int p = static_cast<int>(j.names.size());
  j.A0 = MatrixXd::Zero(6, 6);
  j.B0 = MatrixXd::Zero(6, 2);
  j.A0(kIz, kZ) = 1.0;
  j.B0(kTheta, kPitchRate) = 1.0;
  j.B0(kVu, kThrust) = 1.0 / p_.mass;
  j.A.assign(static_cast<std::size_t>(p), MatrixXd::Zero(6, 6));
  j.B.assign(static_cast<std::size_t>(p), MatrixXd::Zero(6, 2));
  // cos θ
  j.A[0](kX, kVf) = 1.0;
  j.A[0](kZ, kVu) = 1.0;
  j.A[0](kVf, kTheta) = g;
  // sin θ
  j.A[1](kX, kVu) = 1.0;
  j.A[1](kZ, kVf) = -1.0;
  j.A[1](kVu, kTheta) = g;
  // a = ∂ẋ/∂θ, b = ∂ż/∂θ
  j.A[2](kX, kTheta) = 1.0;
  j.A[3](kZ, kTheta) = 1.0;
  if (cor) {
    j.A[4](kVf, kVu) = -1.0;  // ω
    j.A[4](kVu, kVf) = 1.0;
    j.B[5](kVu, kPitchRate) = 1.0;   // v_f
    j.B[6](kVf, kPitchRate) = -1.0;  // v_u
  }
  j.evaluate = [cor](const VectorXd& x, const VectorXd& u) {
    const double c = std::cos(x[kTheta]), s = std::sin(x[kTheta]);
    VectorXd t(cor ? 7 : 4);
    t[0] = c;
    t[1] = s;
    t[2] = -x[kVf] * s + x[kVu] * c;
    t[3] = -x[kVf] * c - x[kVu] * s;
    if (cor) {
      t[4] = u[kPitchRate];
      t[5] = x[kVf];
      t[6] = x[kVu];
    }
    return t;
  };
  j.enclose = [cor](const Box& xs, const Box& us, const ParameterEnclosureOptions& o) {
    std::vector<ParameterGroup> groups;
    const Interval th(xs.lower[kTheta], xs.upper[kTheta]);
    const Interval vf(xs.lower[kVf], xs.upper[kVf]);
    const Interval vu(xs.lower[kVu], xs.upper[kVu]);
    const Interval ci = cos(th), si = sin(th);
    const Interval ai = -vf * si + vu * ci;
    const Interval bi = -vf * ci - vu * si;
    auto boxGroup = [](int i0, int i1, const Interval& x, const Interval& y, const std::string& what) {
      ParameterGroup gr;
      gr.indices = {i0, i1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector2d v((k & 1) ? x.hi : x.lo, (k & 2) ? y.hi : y.lo);
        gr.vertices.emplace_back(v);
      }
      gr.description = what + ": interval box, 4 vertices";
      return gr;
    };
    auto polyGroup = [](int i0, int i1, const std::vector<Eigen::Vector2d>& poly, const std::string& what) {
      ParameterGroup gr;
      gr.indices = {i0, i1};
      for (const auto& v : geometry::convexHull(poly)) gr.vertices.emplace_back(v);
      gr.description = what + ", " + std::to_string(gr.vertices.size()) + " vertices";
      return gr;
    };
    if (o.joint) {
      const auto arc = geometry::arcPolygon(th.lo, th.hi, o.max_piece);
      const auto arc_box = geometry::clipToBox(arc, ci, si);
      if (geometry::hullArea(arc_box) <= (1.0 - o.min_area_gain) * geometry::hullArea(arc)) {
        groups.push_back(polyGroup(0, 1, arc_box, "(cos, sin): arc polygon ∩ box"));
      } else {
        groups.push_back(polyGroup(0, 1, arc, "(cos, sin): arc polygon"));
      }
      const double mf = std::max(std::abs(vf.lo), std::abs(vf.hi));
      const double mu = std::max(std::abs(vu.lo), std::abs(vu.hi));
      const double r = std::nextafter(std::sqrt(mf * mf + mu * mu) * (1.0 + 1e-15), 1e300);
      const auto disk = geometry::diskBoxPolygon(r, ai, bi, o.disk_sides);
      const double box_area = (ai.hi - ai.lo) * (bi.hi - bi.lo);
      if (geometry::hullArea(disk) <= (1.0 - o.min_area_gain) * box_area) {
        groups.push_back(polyGroup(2, 3, disk, "(a, b): disk ∩ box"));
      } else {
        groups.push_back(boxGroup(2, 3, ai, bi, "(a, b)"));
      }
    } else {
      groups.push_back(boxGroup(0, 1, ci, si, "(cos, sin)"));
      groups.push_back(boxGroup(2, 3, ai, bi, "(a, b)"));
    }
    if (cor) {
      const Interval w(us.lower[kPitchRate], us.upper[kPitchRate]);
      for (const auto& [idx, iv] : {std::pair<int, Interval>{4, w}, {5, vf}, {6, vu}}) {
        ParameterGroup gr;
        gr.indices = {idx};
        gr.vertices = {VectorXd::Constant(1, iv.lo), VectorXd::Constant(1, iv.hi)};
        gr.description = "interval";
        groups.push_back(gr);
      }
    }
    return groups;
  };
  return j;
}

}  // namespace tubewalk::core
