#include "tubewalk/core/sets.hpp"

#include <stdexcept>

#include "tubewalk/core/assert.hpp"

namespace tubewalk::core {

std::string toString(LpStatus s) {
  switch (s) {
    case LpStatus::kOptimal: return "optimal";
    case LpStatus::kInfeasible: return "infeasible";
    case LpStatus::kUnbounded: return "unbounded";
    case LpStatus::kError: return "error";
  }
  return "error";
}

Box::Box(VectorXd lo, VectorXd up) : lower(std::move(lo)), upper(std::move(up)) {
  TUBEWALK_DEMAND(lower.size() == upper.size(), "Box bounds of different sizes");
}

Box Box::symmetric(const VectorXd& radius) { return Box(-radius, radius); }

bool Box::empty() const { return (lower.array() > upper.array()).any(); }

bool Box::contains(const VectorXd& x, double tol) const {
  return x.size() == dim() && (x.array() >= lower.array() - tol).all() && (x.array() <= upper.array() + tol).all();
}

double Box::support(const VectorXd& d) const {
  TUBEWALK_ASSERT(d.size() == dim(), "direction size");
  return (d.array() * lower.array()).max(d.array() * upper.array()).sum();
}

Box Box::operator+(const Box& o) const { return Box(lower + o.lower, upper + o.upper); }

VectorXd Box::vertex(unsigned long long k) const {
  VectorXd v(dim());
  for (Index i = 0; i < dim(); ++i) v[i] = ((k >> i) & 1ULL) ? upper[i] : lower[i];
  return v;
}

HPolytope::HPolytope(MatrixXd H_, VectorXd h_) : H(std::move(H_)), h(std::move(h_)) {
  TUBEWALK_DEMAND(H.rows() == h.size(), "HPolytope rows of H and h differ");
}

HPolytope HPolytope::fromBox(const Box& b) {
  const Index n = b.dim();
  MatrixXd H(2 * n, n);
  VectorXd h(2 * n);
  H.topRows(n) = MatrixXd::Identity(n, n);
  H.bottomRows(n) = -MatrixXd::Identity(n, n);
  h.head(n) = b.upper;
  h.tail(n) = -b.lower;
  return HPolytope(H, h);
}

bool HPolytope::contains(const VectorXd& x, double tol) const {
  return x.size() == dim() && ((H * x - h).array() <= tol).all();
}

LpResult HPolytope::support(const VectorXd& d, LpSolver& lp) const { return lp.maximize(d, H, h); }

Box HPolytope::boundingBox(LpSolver& lp) const {
  const Index n = dim();
  Box b{VectorXd(n), VectorXd(n)};
  for (Index i = 0; i < n; ++i) {
    VectorXd e = VectorXd::Unit(n, i);
    const LpResult up = lp.maximize(e, H, h);
    const LpResult lo = lp.maximize(-e, H, h);
    if (!up.optimal() || !lo.optimal())
      throw std::runtime_error("HPolytope::boundingBox: polytope is " + toString(up.optimal() ? lo.status : up.status));
    b.upper[i] = up.value;
    b.lower[i] = -lo.value;
  }
  return b;
}

}  // namespace tubewalk::core
