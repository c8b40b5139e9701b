// Proved bound of the change of the discretisation error between the design map and the plant
// (the W part that used to be sampled, issue 13).
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/interval.hpp"
#include "parallel.hpp"
#include "sub_boxes.hpp"
#include "tubewalk/design/plant_correction.hpp"
#include "tubewalk/design/tube_sets.hpp"

namespace tubewalk::design {
namespace {

constexpr int kSegmentPieces = 8;  ///< pieces of the mean-value segment
constexpr double kSumPad = 1e-13;  ///< widening of the double sums, relative to their absolute sums

/// Entry bounds of ∂δ = ∂(f_plant − f_design)/∂(x, u) over a box, n × (n + m), by forward-mode
/// derivatives in interval arithmetic through both discretisations.
struct DeltaBounds {
  MatrixXd lo, hi;
};

DeltaBounds deltaJacobianBounds(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                const VectorXd& lo, const VectorXd& hi) {
  using core::Interval;
  using core::IntervalDual;
  const int n = design_map.stateDim(), m = design_map.inputDim(), q = n + m;
  VectorX<IntervalDual> x(n), u(m), fd(n), fp(n);
  for (int i = 0; i < n; ++i) x[i] = IntervalDual(Interval(lo[i], hi[i]), q, i);
  for (int i = 0; i < m; ++i) u[i] = IntervalDual(Interval(lo[n + i], hi[n + i]), q, n + i);
  design_map.step(x, u, fd);
  plant.step(x, u, fp);
  DeltaBounds b{MatrixXd::Zero(n, q), MatrixXd::Zero(n, q)};
  for (int r = 0; r < n; ++r) {
    const IntervalDual d = fp[r] - fd[r];
    for (int c = 0; c < q; ++c) {
      const Interval iv = d.d.empty() ? Interval(0.0) : d.d[static_cast<std::size_t>(c)];
      b.lo(r, c) = iv.lo;
      b.hi(r, c) = iv.hi;
    }
  }
  return b;
}

/// Interval product row bound Σ_c [a_c, b_c]·[l_c, h_c], widened for the rounding of the sum.
void intervalRow(const MatrixXd& dlo, const MatrixXd& dhi, Index row, const VectorXd& l, const VectorXd& h, double& lo,
                 double& hi) {
  lo = 0.0;
  hi = 0.0;
  double mag = 0.0;
  for (Index c = 0; c < l.size(); ++c) {
    const double p[4] = {detail::boundProduct(dlo(row, c), l[c]), detail::boundProduct(dlo(row, c), h[c]),
                         detail::boundProduct(dhi(row, c), l[c]), detail::boundProduct(dhi(row, c), h[c])};
    lo += std::min(std::min(p[0], p[1]), std::min(p[2], p[3]));
    hi += std::max(std::max(p[0], p[1]), std::max(p[2], p[3]));
    mag += std::max(std::max(std::abs(p[0]), std::abs(p[1])), std::max(std::abs(p[2]), std::abs(p[3])));
  }
  const double pad = kSumPad * mag + 1e-300;
  lo -= pad;
  hi += pad;
}

/// Split counts per coordinate of the reference box [lo, hi] (detail::splitPieces): the
/// coordinates the enclosure `bounds` over the widened box (`widen`: reference sub-box → the box
/// the enclosure is taken over) depends on, in pieces of a quarter of the deviation width.
template <class Widen, class Bounds>
std::vector<int> splitPieces(const VectorXd& lo, const VectorXd& hi, const VectorXd& dev_lo, const VectorXd& dev_hi,
                             int max_boxes, const Widen& widen, const Bounds& bounds) {
  VectorXd fl, fh;
  widen(lo, hi, fl, fh);
  const DeltaBounds full = bounds(fl, fh);
  auto depends = [&](Index c) {
    VectorXd a = lo, b = hi;
    a[c] = b[c] = 0.5 * (lo[c] + hi[c]);
    VectorXd sl, sh;
    widen(a, b, sl, sh);
    const DeltaBounds fixed = bounds(sl, sh);
    return !((fixed.lo - full.lo).cwiseAbs().maxCoeff() <= 1e-15 && (fixed.hi - full.hi).cwiseAbs().maxCoeff() <= 1e-15);
  };
  return detail::splitPieces(lo, hi, max_boxes, depends,
                             [&](Index c) { return std::max(dev_hi[c] - dev_lo[c], 1e-12) / 4.0; });
}

using detail::boxCount;
using detail::subBox;

}  // namespace

std::string toString(BoundMethod m) {
  switch (m) {
    case BoundMethod::kAssumed: return "given";
    case BoundMethod::kProved: return "proved";
    case BoundMethod::kSampled: return "sampled";
  }
  return "sampled";
}

bool sameDiscreteMap(const core::DiscreteModel& a, const core::DiscreteModel& b) {
  const core::Discretization& da = a.discretization();
  const core::Discretization& db = b.discretization();
  if (da.method != db.method || da.substeps != db.substeps || da.sample_time != db.sample_time) return false;
  if (a.continuousPtr() == b.continuousPtr()) return true;
  return a.continuous().name() == b.continuous().name() && a.continuous().parameters() == b.continuous().parameters();
}

core::Box provedDiscretizationErrorChange(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                          const core::Box& ref_states, const core::Box& ref_inputs,
                                          const core::Box& state_error, const core::Box& input_deviation,
                                          const core::Box& input_limits, int max_boxes, DiscretizationErrorInfo* info,
                                          const MatrixXd* correction) {
  const Index n = design_map.stateDim(), m = design_map.inputDim(), q = n + m;
  TUBEWALK_DEMAND(plant.stateDim() == n && plant.inputDim() == m, "provedDiscretizationErrorChange: map sizes");
  TUBEWALK_DEMAND(ref_states.dim() == n && state_error.dim() == n, "provedDiscretizationErrorChange: state sizes");
  TUBEWALK_DEMAND(ref_inputs.dim() == m && input_deviation.dim() == m && input_limits.dim() == m,
                  "provedDiscretizationErrorChange: input sizes");
  TUBEWALK_DEMAND(max_boxes >= 1, "provedDiscretizationErrorChange: max_boxes >= 1");
  core::Box out(VectorXd::Zero(n), VectorXd::Zero(n));
  if (sameDiscreteMap(design_map, plant)) {
    if (info != nullptr) {
      info->same_map = true;
      info->boxes = 0;
      info->pieces.assign(static_cast<std::size_t>(q), 0);
    }
    return out;
  }
  VectorXd lo(q), hi(q), dev_lo(q), dev_hi(q), ulo(q), uhi(q);
  lo << ref_states.lower, ref_inputs.lower;
  hi << ref_states.upper, ref_inputs.upper;
  dev_lo << state_error.lower, input_deviation.lower;
  dev_hi << state_error.upper, input_deviation.upper;
  TUBEWALK_DEMAND((dev_lo.array() <= 0.0).all() && (dev_hi.array() >= 0.0).all(),
                  "provedDiscretizationErrorChange: deviation boxes must contain 0");
  // Box of the points within the deviation of [a, b] (fraction s of it), inputs intersected with U
  // (the reference input and the applied input are in U, so is the segment between them).
  auto pieceBox = [&](const VectorXd& a, const VectorXd& b, double s, VectorXd& pl, VectorXd& ph) {
    pl = a + s * dev_lo;
    ph = b + s * dev_hi;
    for (Index c = n; c < q; ++c) {
      pl[c] = std::max(pl[c], input_limits.lower[c - n]);
      ph[c] = std::min(ph[c], input_limits.upper[c - n]);
      if (pl[c] > ph[c]) pl[c] = ph[c] = std::clamp(0.5 * (a[c] + b[c]), input_limits.lower[c - n], input_limits.upper[c - n]);
    }
  };
  // Coordinates ∂δ depends on over the whole segment box, in pieces of a quarter of the deviation.
  const std::vector<int> pieces = splitPieces(
      lo, hi, dev_lo, dev_hi, max_boxes,
      [&](const VectorXd& a, const VectorXd& b, VectorXd& pl, VectorXd& ph) { pieceBox(a, b, 1.0, pl, ph); },
      [&](const VectorXd& pl, const VectorXd& ph) { return deltaJacobianBounds(design_map, plant, pl, ph); });
  const long count = boxCount(pieces);
  // Sub-boxes in parallel (decision 104); each writes its own column, reduced in order below.
  MatrixXd part_lo(n, count), part_hi(n, count);
  detail::parallelFor(count, [&](long s) {
    VectorXd a, b;
    subBox(s, pieces, lo, hi, a, b);
    // Mean of ∂δ over the segment: on s ∈ [s_k, s_{k+1}] the point lies in the sub-box moved by
    // [0, s_{k+1}]·deviation (the deviation box contains 0), so the mean lies in the average of
    // the piece enclosures.
    MatrixXd mlo = MatrixXd::Zero(n, q), mhi = MatrixXd::Zero(n, q);
    for (int k = 0; k < kSegmentPieces; ++k) {
      VectorXd pl, ph;
      pieceBox(a, b, static_cast<double>(k + 1) / kSegmentPieces, pl, ph);
      DeltaBounds J = deltaJacobianBounds(design_map, plant, pl, ph);
      if (correction != nullptr && correction->size() > 0) {
        // The fitted part of ∂δ is in the node's polytope: only ∂δ − Σ φ_j C_j is left for W.
        MatrixXd clo, chi;
        correctionBounds(design_map, *correction, core::Box(pl.head(n), ph.head(n)), core::Box(pl.tail(m), ph.tail(m)),
                         clo, chi);
        J.lo -= chi;
        J.hi -= clo;
      }
      mlo += J.lo / kSegmentPieces;
      mhi += J.hi / kSegmentPieces;
    }
    // The averaging above is rounded; widen each entry by a relative 1e-13 (far above the few
    // ulps of eight additions and a division by a power of two, which is exact).
    const MatrixXd pad = kSumPad * mlo.cwiseAbs().cwiseMax(mhi.cwiseAbs());
    mlo -= pad;
    mhi += pad;
    for (Index row = 0; row < n; ++row) {
      double wl = 0.0, wh = 0.0;
      intervalRow(mlo, mhi, row, dev_lo, dev_hi, wl, wh);
      part_lo(row, s) = wl;
      part_hi(row, s) = wh;
    }
  });
  for (long s = 0; s < count; ++s)
    for (Index row = 0; row < n; ++row) {
      detail::hullLower(out.lower[row], part_lo(row, s));
      detail::hullUpper(out.upper[row], part_hi(row, s));
    }
  if (info != nullptr) {
    info->same_map = false;
    info->boxes = count;
    info->pieces = pieces;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Second-order bound of the linearisation remainder (decision 140).
namespace {

/// Entry bounds of ∂f over a box (n × (n + m)), forward mode in interval arithmetic.
DeltaBounds mapJacobianBounds(const core::DiscreteModel& map, const VectorXd& lo, const VectorXd& hi) {
  using core::Interval;
  using core::IntervalDual;
  const int n = map.stateDim(), m = map.inputDim(), q = n + m;
  VectorX<IntervalDual> x(n), u(m), f(n);
  for (int i = 0; i < n; ++i) x[i] = IntervalDual(Interval(lo[i], hi[i]), q, i);
  for (int i = 0; i < m; ++i) u[i] = IntervalDual(Interval(lo[n + i], hi[n + i]), q, n + i);
  map.step(x, u, f);
  DeltaBounds b{MatrixXd::Zero(n, q), MatrixXd::Zero(n, q)};
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < q; ++c) {
      const Interval iv = f[r].d.empty() ? Interval(0.0) : f[r].d[static_cast<std::size_t>(c)];
      b.lo(r, c) = iv.lo;
      b.hi(r, c) = iv.hi;
    }
  return b;
}

/// Per row r, an interval enclosing ½ Δξᵀ ∂²f_r(ξ) Δξ for every ξ in [lo, hi] and Δξ in
/// [dl, dh], from one second-order forward pass in interval arithmetic over the box: the diagonal
/// terms with the tight square of Δξ_a, the off-diagonal ones as H_ab Δξ_a Δξ_b (a < b, counted
/// twice), the sums widened for their rounding.
///
/// Only the variables in `active` (ascending indices of ξ = (x, u)) are seeded; the others enter
/// as interval constants over their range. That is exact for every Hessian entry of two active
/// variables (each entry of the second-order forward mode is computed from the same entries of
/// its operands alone), and the left-out entries are those curvatureVariables proved to be 0 on
/// a box containing [lo, hi]: the sum below then differs from the full one only by exact zeros
/// (decision 168). The pad keeps the full q.
void curvatureRows(const core::DiscreteModel& map, const VectorXd& lo, const VectorXd& hi, const VectorXd& dl,
                   const VectorXd& dh, const std::vector<int>& active, VectorXd& out_lo, VectorXd& out_hi) {
  using core::Interval;
  using core::IntervalHessian;
  const int n = map.stateDim(), m = map.inputDim(), q = n + m;
  const int qa = static_cast<int>(active.size());
  std::vector<int> slot(static_cast<std::size_t>(q), -1);  // seed position of each variable, −1: constant
  for (int k = 0; k < qa; ++k) slot[static_cast<std::size_t>(active[static_cast<std::size_t>(k)])] = k;
  VectorX<IntervalHessian> x(n), u(m), f(n);
  auto seed = [&](int i) {
    const Interval v(lo[i], hi[i]);
    const int k = slot[static_cast<std::size_t>(i)];
    return k >= 0 ? IntervalHessian(v, qa, k) : IntervalHessian(v);
  };
  for (int i = 0; i < n; ++i) x[i] = seed(i);
  for (int i = 0; i < m; ++i) u[i] = seed(n + i);
  map.step(x, u, f);
  out_lo.resize(n);
  out_hi.resize(n);
  std::vector<Interval> dev(static_cast<std::size_t>(q));
  for (int a = 0; a < q; ++a) dev[static_cast<std::size_t>(a)] = Interval(dl[a], dh[a]);
  for (int r = 0; r < n; ++r) {
    Interval acc(0.0);
    double mag = 0.0;
    for (int ka = 0; ka < qa; ++ka)
      for (int kb = ka; kb < qa; ++kb) {
        const auto a = static_cast<std::size_t>(active[static_cast<std::size_t>(ka)]);
        const auto b = static_cast<std::size_t>(active[static_cast<std::size_t>(kb)]);
        const Interval h = f[r].hess(static_cast<std::size_t>(ka), static_cast<std::size_t>(kb));
        const Interval t = a == b ? Interval(0.5) * h * sqr(dev[a]) : h * (dev[a] * dev[b]);
        acc = acc + t;
        mag = std::max(mag, std::max(std::abs(t.lo), std::abs(t.hi)));
      }
    // Interval operations round outward already; the pad covers nothing but is kept symmetric
    // with intervalRow so that the two halves of the bound are widened alike.
    const double pad = kSumPad * mag * q * q + 1e-300;
    out_lo[r] = acc.lo - pad;
    out_hi[r] = acc.hi + pad;
  }
}

/// The variables of ξ = (x, u) with a second derivative of the map on the box [lo, hi]: a
/// variable is left out when every Hessian entry of its row, in every output row, encloses
/// exactly [0, 0] over the box (one second-order forward pass over all q variables). The
/// enclosure holds the true second derivatives, so they are 0 on the box and on every box inside
/// it. A non-finite or non-zero entry keeps the variable (decision 168).
std::vector<int> curvatureVariables(const core::DiscreteModel& map, const VectorXd& lo, const VectorXd& hi) {
  using core::Interval;
  using core::IntervalHessian;
  const int n = map.stateDim(), m = map.inputDim(), q = n + m;
  VectorX<IntervalHessian> x(n), u(m), f(n);
  for (int i = 0; i < n; ++i) x[i] = IntervalHessian(Interval(lo[i], hi[i]), q, i);
  for (int i = 0; i < m; ++i) u[i] = IntervalHessian(Interval(lo[n + i], hi[n + i]), q, n + i);
  map.step(x, u, f);
  std::vector<int> active;
  for (int a = 0; a < q; ++a) {
    bool zero = true;
    for (int r = 0; r < n && zero; ++r)
      for (int b = 0; b < q && zero; ++b) {
        const Interval h = f[r].hess(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
        zero = h.lo == 0.0 && h.hi == 0.0;
      }
    if (!zero) active.push_back(a);
  }
  return active;
}

}  // namespace

core::Box provedLinearisationRemainder(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                       const core::Box& ref_states, const core::Box& ref_inputs,
                                       const core::Box& state_error, const core::Box& input_deviation,
                                       const core::Box& input_limits, int max_boxes, LinearisationRemainderInfo* info,
                                       const MatrixXd* correction) {
  const Index n = design_map.stateDim(), m = design_map.inputDim(), q = n + m;
  TUBEWALK_DEMAND(plant.stateDim() == n && plant.inputDim() == m, "provedLinearisationRemainder: map sizes");
  TUBEWALK_DEMAND(ref_states.dim() == n && state_error.dim() == n, "provedLinearisationRemainder: state sizes");
  TUBEWALK_DEMAND(ref_inputs.dim() == m && input_deviation.dim() == m && input_limits.dim() == m,
                  "provedLinearisationRemainder: input sizes");
  TUBEWALK_DEMAND(max_boxes >= 1, "provedLinearisationRemainder: max_boxes >= 1");
  const bool corrected = correction != nullptr && correction->size() > 0;
  // With the same map and no correction the prediction's Jacobian is the plant's: g = 0 exactly.
  const bool exact_jacobian = !corrected && sameDiscreteMap(design_map, plant);
  VectorXd lo(q), hi(q), dev_lo(q), dev_hi(q);
  lo << ref_states.lower, ref_inputs.lower;
  hi << ref_states.upper, ref_inputs.upper;
  dev_lo << state_error.lower, input_deviation.lower;
  dev_hi << state_error.upper, input_deviation.upper;
  TUBEWALK_DEMAND((dev_lo.array() <= 0.0).all() && (dev_hi.array() >= 0.0).all(),
                  "provedLinearisationRemainder: deviation boxes must contain 0");
  // Segment box of a reference sub-box: the points ξ_ref + sΔξ, s ∈ [0, 1], inputs within U.
  auto segmentBox = [&](const VectorXd& a, const VectorXd& b, VectorXd& pl, VectorXd& ph) {
    pl = a + dev_lo;
    ph = b + dev_hi;
    for (Index c = n; c < q; ++c) {
      pl[c] = std::max(pl[c], input_limits.lower[c - n]);
      ph[c] = std::min(ph[c], input_limits.upper[c - n]);
      if (pl[c] > ph[c]) pl[c] = ph[c] = std::clamp(0.5 * (a[c] + b[c]), input_limits.lower[c - n], input_limits.upper[c - n]);
    }
  };
  // Split coordinates: those the plant's Jacobian depends on over the segment box, in pieces of a
  // quarter of the deviation width.
  const std::vector<int> pieces = splitPieces(lo, hi, dev_lo, dev_hi, max_boxes, segmentBox,
                                              [&](const VectorXd& pl, const VectorXd& ph) { return mapJacobianBounds(plant, pl, ph); });
  const long count = boxCount(pieces);
  // The variables with curvature on the hull of every sub-box's segment box (decision 168).
  std::vector<int> active;
  {
    VectorXd hull_lo = VectorXd::Constant(q, std::numeric_limits<double>::infinity());
    VectorXd hull_hi = VectorXd::Constant(q, -std::numeric_limits<double>::infinity());
    VectorXd a, b, pl, ph;
    for (long s = 0; s < count; ++s) {
      subBox(s, pieces, lo, hi, a, b);
      segmentBox(a, b, pl, ph);
      hull_lo = hull_lo.cwiseMin(pl);
      hull_hi = hull_hi.cwiseMax(ph);
    }
    try {
      active = curvatureVariables(plant, hull_lo, hull_hi);
    } catch (const std::exception&) {  // e.g. a log whose argument's enclosure on the hull reaches 0
      active.clear();
      for (int k = 0; k < static_cast<int>(q); ++k) active.push_back(k);
    }
  }
  MatrixXd first_lo(n, count), first_hi(n, count), second_lo(n, count), second_hi(n, count);
  detail::parallelFor(count, [&](long s) {
    VectorXd a, b;
    subBox(s, pieces, lo, hi, a, b);
    // First order: g(ξ_ref) Δξ with g = ∂f_plant − J_pred over the reference sub-box, J_pred the
    // prediction's Jacobian (the design map's, plus the fitted correction Σ φ_j C_j).
    MatrixXd glo = MatrixXd::Zero(n, q), ghi = MatrixXd::Zero(n, q);
    if (!exact_jacobian) {
      DeltaBounds g = deltaJacobianBounds(design_map, plant, a, b);
      if (corrected) {
        MatrixXd clo, chi;
        correctionBounds(design_map, *correction, core::Box(a.head(n), b.head(n)), core::Box(a.tail(m), b.tail(m)), clo, chi);
        g.lo -= chi;
        g.hi -= clo;
      }
      glo = g.lo;
      ghi = g.hi;
    }
    for (Index row = 0; row < n; ++row) {
      double wl = 0.0, wh = 0.0;
      intervalRow(glo, ghi, row, dev_lo, dev_hi, wl, wh);
      first_lo(row, s) = wl;
      first_hi(row, s) = wh;
    }
    // Second order: ∫₀¹ (1 − s) Δξᵀ ∂²f_plant(ξ_ref + sΔξ) Δξ ds ∈ ½ Δξᵀ [∂²f_plant(segment box)] Δξ.
    VectorXd pl, ph, cl, ch;
    segmentBox(a, b, pl, ph);
    curvatureRows(plant, pl, ph, dev_lo, dev_hi, active, cl, ch);
    second_lo.col(s) = cl;
    second_hi.col(s) = ch;
  });
  core::Box out(VectorXd::Zero(n), VectorXd::Zero(n));
  VectorXd f1lo = VectorXd::Zero(n), f1hi = VectorXd::Zero(n), s2lo = VectorXd::Zero(n), s2hi = VectorXd::Zero(n);
  for (long s = 0; s < count; ++s)
    for (Index row = 0; row < n; ++row) {
      // Both halves hold at the same (ξ_ref, Δξ): their sum bounds w; widen it for its rounding.
      const double l = first_lo(row, s) + second_lo(row, s), h = first_hi(row, s) + second_hi(row, s);
      const double pad = kSumPad * (std::abs(l) + std::abs(h)) + 1e-300;
      detail::hullLower(out.lower[row], l - pad);
      detail::hullUpper(out.upper[row], h + pad);
      detail::hullLower(f1lo[row], first_lo(row, s));
      detail::hullUpper(f1hi[row], first_hi(row, s));
      detail::hullLower(s2lo[row], second_lo(row, s));
      detail::hullUpper(s2hi[row], second_hi(row, s));
    }
  if (info != nullptr) {
    info->boxes = count;
    info->pieces = pieces;
    info->first_order = core::Box(f1lo, f1hi);
    info->second_order = core::Box(s2lo, s2hi);
    info->finite = out.lower.allFinite() && out.upper.allFinite();
  }
  return out;
}

}  // namespace tubewalk::design
