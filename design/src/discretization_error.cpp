// Proved bound of the change of the discretisation error between the design map and the plant
// (the W part that used to be sampled, issue 13).
#include <algorithm>
#include <cmath>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/interval.hpp"
#include "parallel.hpp"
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
    const double p[4] = {dlo(row, c) * l[c], dlo(row, c) * h[c], dhi(row, c) * l[c], dhi(row, c) * h[c]};
    lo += std::min(std::min(p[0], p[1]), std::min(p[2], p[3]));
    hi += std::max(std::max(p[0], p[1]), std::max(p[2], p[3]));
    mag += std::max(std::max(std::abs(p[0]), std::abs(p[1])), std::max(std::abs(p[2]), std::abs(p[3])));
  }
  const double pad = kSumPad * mag + 1e-300;
  lo -= pad;
  hi += pad;
}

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
  // Coordinates ∂δ depends on over the whole segment box: fixing one at its centre must change the
  // enclosure. Pieces of a quarter of the deviation width (at least one).
  VectorXd fl, fh;
  pieceBox(lo, hi, 1.0, fl, fh);
  const DeltaBounds full = deltaJacobianBounds(design_map, plant, fl, fh);
  std::vector<int> pieces(static_cast<std::size_t>(q), 1);
  for (Index c = 0; c < q; ++c) {
    if (!(hi[c] > lo[c])) continue;
    VectorXd a = lo, b = hi;
    a[c] = b[c] = 0.5 * (lo[c] + hi[c]);
    VectorXd sl, sh;
    pieceBox(a, b, 1.0, sl, sh);
    const DeltaBounds fixed = deltaJacobianBounds(design_map, plant, sl, sh);
    if ((fixed.lo - full.lo).cwiseAbs().maxCoeff() <= 1e-15 && (fixed.hi - full.hi).cwiseAbs().maxCoeff() <= 1e-15) continue;
    const double d = std::max(dev_hi[c] - dev_lo[c], 1e-12) / 4.0;
    pieces[static_cast<std::size_t>(c)] = std::max(1, static_cast<int>(std::ceil((hi[c] - lo[c]) / d)));
  }
  auto total = [&]() {
    double t = 1.0;
    for (int p : pieces) t *= p;
    return t;
  };
  while (total() > max_boxes) {
    auto it = std::max_element(pieces.begin(), pieces.end());
    *it = std::max(1, *it / 2);
  }
  const long count = static_cast<long>(total());
  // Sub-boxes in parallel (decision 104); each writes its own column, reduced in order below.
  MatrixXd part_lo(n, count), part_hi(n, count);
  detail::parallelFor(count, [&](long s) {
    long r = s;
    VectorXd a(q), b(q);
    for (Index c = 0; c < q; ++c) {
      const int p = pieces[static_cast<std::size_t>(c)];
      const int k = static_cast<int>(r % p);
      r /= p;
      const double w = (hi[c] - lo[c]) / p;
      a[c] = k == 0 ? lo[c] : lo[c] + k * w;
      b[c] = k + 1 == p ? hi[c] : lo[c] + (k + 1) * w;
    }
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
      out.lower[row] = std::min(out.lower[row], part_lo(row, s));
      out.upper[row] = std::max(out.upper[row], part_hi(row, s));
    }
  if (info != nullptr) {
    info->same_map = false;
    info->boxes = count;
    info->pieces = pieces;
  }
  return out;
}

}  // namespace tubewalk::design
