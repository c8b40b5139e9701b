// Effective disturbance, template RPI sets with certified inflation, Raković et al. 2005 and the
// ellipsoidal tube (SPEC §5).
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/design/jacobian_polytope.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/plant_correction.hpp"
#include "tubewalk/design/tube_sets.hpp"
#include "group_max.hpp"
#include "parallel.hpp"
#include "proof_duals.hpp"
#include "sub_boxes.hpp"

namespace tubewalk::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kPolicyFirst = 10;   ///< fixed-point iterations before the first policy-iteration attempt
constexpr int kPolicySwitch = 20;  ///< and before the second, when the first did not certify
constexpr int kSegmentPieces = 8;  ///< pieces of the mean-value segment in localModelMismatchBox  ///< fixed-point iterations before trying policy iteration

/// Objectives Φᵀ t_j of every (node, row), duplicates within a (node, row) group removed.
struct ObjectiveSet {
  MatrixXd C;                 ///< one objective per row
  std::vector<int> node;      ///< node index of each objective
  std::vector<int> row;       ///< template row of each objective
};

/// With `source`: the objective of each (node i, row j, loop v), in this loop order (a duplicate
/// names the objective it duplicates).
ObjectiveSet buildObjectives(const MatrixXd& T, const std::vector<std::vector<MatrixXd>>& loops,
                             std::vector<int>* source = nullptr) {
  std::vector<VectorXd> objs;
  ObjectiveSet o;
  for (std::size_t i = 0; i < loops.size(); ++i)
    for (Index j = 0; j < T.rows(); ++j) {
      const std::size_t first = objs.size();
      for (const MatrixXd& Phi : loops[i]) {
        VectorXd a = Phi.transpose() * T.row(j).transpose();
        bool dup = false;
        std::size_t k = first;
        for (; k < objs.size() && !dup; ++k)
          dup = (objs[k] - a).lpNorm<Eigen::Infinity>() <= 1e-15 * (1.0 + a.lpNorm<Eigen::Infinity>());
        if (source != nullptr) source->push_back(static_cast<int>(dup ? k - 1 : objs.size()));
        if (dup) continue;
        objs.push_back(std::move(a));
        o.node.push_back(static_cast<int>(i));
        o.row.push_back(static_cast<int>(j));
      }
    }
  o.C.resize(static_cast<Index>(objs.size()), T.cols());
  for (std::size_t k = 0; k < objs.size(); ++k) o.C.row(static_cast<Index>(k)) = objs[k].transpose();
  return o;
}

/// F(c) for the template set {T e ≤ c}. Returns false when an LP failed or is unbounded. With
/// `duals` (GLPK only), the optimal multipliers of every objective.
bool mapF(const ObjectiveSet& o, const MatrixXd& T, const VectorXd& c, const std::vector<VectorXd>& w,
          core::LpSolver& lp, VectorXd& F, GlpkLpSolver::SparseDuals* duals = nullptr,
          detail::GroupMaxBatch* gm = nullptr) {
  auto* glpk = dynamic_cast<GlpkLpSolver*>(&lp);
  if (gm != nullptr && duals == nullptr && glpk != nullptr) {  // only the row maxima: bounded solves (decision 154)
    VectorXd off(o.C.rows());
    for (Index k = 0; k < off.size(); ++k)
      off[k] = w[static_cast<std::size_t>(o.node[static_cast<std::size_t>(k)])][o.row[static_cast<std::size_t>(k)]];
    return gm->groupMax(o.C, T, c, o.row, off, T.rows(), F);
  }
  const VectorXd vals = glpk != nullptr ? glpk->maximizeBatch(o.C, T, c, duals) : maximizeRows(lp, o.C, T, c);
  const std::size_t nodes = w.size();
  MatrixXd G = MatrixXd::Constant(T.rows(), static_cast<Index>(nodes), -kInf);
  for (Index k = 0; k < vals.size(); ++k) {
    if (!std::isfinite(vals[k])) return false;
    double& g = G(o.row[static_cast<std::size_t>(k)], o.node[static_cast<std::size_t>(k)]);
    g = std::max(g, vals[k]);
  }
  F = VectorXd::Constant(T.rows(), -kInf);
  for (std::size_t i = 0; i < nodes; ++i)
    for (Index j = 0; j < T.rows(); ++j) F[j] = std::max(F[j], G(j, static_cast<Index>(i)) + w[i][j]);
  return true;
}

/// For fixed multipliers (one λ_k per objective k of row j, node i), the least c with
/// c_j ≥ λ_kᵀc + h_{W_i}(t_j) for every objective k: the least fixed point of the max-affine
/// monotone map G(c)_j = max_k λ_kᵀc + w_k. Howard's policy iteration on the choice of k per row
/// (decision 103): for a policy σ solve (I − Λ_σ) c = w_σ, then switch each row to its maximising
/// objective while that strictly increases it; c increases monotonically and the iteration ends
/// at the fixed point in finitely many steps. When a c ≥ 0 with G(c) ≤ c exists every Λ_σ has
/// spectral radius < 1, so every solve is well posed; otherwise (a solve is singular, non-finite
/// or negative) the least c does not exist and false is returned. This replaces an LP in r
/// variables with K + r rows (6 664 × 136 on the forward tube) by a few r×r solves.
using SparseRows = Eigen::SparseMatrix<double, Eigen::RowMajor>;

/// The multipliers of maximizeBatch's compressed rows as an Eigen matrix (the same entries, in the
/// same order, as the sparse view of the dense matrix; decision 166).
SparseRows sparseRowsOf(const GlpkLpSolver::SparseDuals& d) {
  if (d.rows == 0) return SparseRows(0, 0);
  return Eigen::Map<const SparseRows>(d.rows, d.cols, static_cast<Index>(d.values.size()), d.start.data(),
                                      d.index.data(), d.values.data());
}

bool leastFixedPoint(const ObjectiveSet& o, const SparseRows& duals, const std::vector<VectorXd>& w, Index r,
                     const VectorXd& c_start, VectorXd& c_out) {
  const Index K = o.C.rows();
  // Each objective has at most n non-zero multipliers (a vertex basis; GLPK's can have more): the
  // products below in sparse form cost K·n instead of K·r (decision 153).
  VectorXd wk(K);
  for (Index k = 0; k < K; ++k)
    wk[k] = w[static_cast<std::size_t>(o.node[static_cast<std::size_t>(k)])][o.row[static_cast<std::size_t>(k)]];
  // Start: each row's maximiser at c_start.
  std::vector<Index> sigma(static_cast<std::size_t>(r), -1);
  VectorXd best = VectorXd::Constant(r, -kInf);
  VectorXd vals = duals * c_start + wk;
  for (Index k = 0; k < K; ++k) {
    const Index j = o.row[static_cast<std::size_t>(k)];
    if (vals[k] > best[j]) {
      best[j] = vals[k];
      sigma[static_cast<std::size_t>(j)] = k;
    }
  }
  for (Index j = 0; j < r; ++j)
    if (sigma[static_cast<std::size_t>(j)] < 0) return false;
  VectorXd c;
  for (int round = 0; round < 200; ++round) {
    MatrixXd M = MatrixXd::Identity(r, r);
    VectorXd rhs(r);
    for (Index j = 0; j < r; ++j) {
      const Index k = sigma[static_cast<std::size_t>(j)];
      M.row(j) -= duals.row(k);
      rhs[j] = wk[k];
    }
    const Eigen::PartialPivLU<MatrixXd> lu(M);
    c = lu.solve(rhs);
    if (!c.allFinite() || c.minCoeff() < 0.0 || (M * c - rhs).lpNorm<Eigen::Infinity>() > 1e-9 * (1.0 + rhs.lpNorm<Eigen::Infinity>()))
      return false;
    vals = duals * c + wk;
    std::vector<Index> arg(sigma);
    for (Index k = 0; k < K; ++k) {
      const Index j = o.row[static_cast<std::size_t>(k)];
      if (vals[k] > vals[arg[static_cast<std::size_t>(j)]]) arg[static_cast<std::size_t>(j)] = k;
    }
    bool changed = false;
    for (Index j = 0; j < r; ++j) {
      const Index cur = sigma[static_cast<std::size_t>(j)];
      const Index k = arg[static_cast<std::size_t>(j)];
      if (k != cur && vals[k] > vals[cur] + 1e-12 * (1.0 + std::abs(c[j]))) {
        sigma[static_cast<std::size_t>(j)] = k;
        changed = true;
      }
    }
    if (!changed) {
      c_out = c;
      return true;
    }
  }
  return false;
}

/// The fixed-point iteration has settled when the inflation μ = τ / (min h_W − τ) it would need
/// is at most the target (decision 31); shared by the common and the per-node iteration.
bool settled(double tau, double hmin, double mu_target) { return tau < hmin && tau / (hmin - tau) <= mu_target; }

/// One step c ← max(F(c), c), keeping the previous iterate and step for the extrapolation.
void advance(VectorXd& c, const VectorXd& F, VectorXd& c_prev, VectorXd& d_prev) {
  const VectorXd cn = F.cwiseMax(c);
  if (c_prev.size() == c.size()) d_prev = c - c_prev;
  c_prev = c;
  c = cn;
}

/// Downward steps from an RPI offset vector `best` with F = F(best) ≤ best, shared by the common
/// and the per-node extrapolation: best ← F(best) while `step(next, Fn)` (Fn = F(next) computed,
/// and next RPI: Fn ≤ next) holds, at most 30 times, stopping when a step gains less than 1e-3 of
/// the largest offset. Returns the steps taken.
template <class Step>
int downwardSteps(VectorXd& best, VectorXd& F, const Step& step) {
  int down = 0;
  for (; down < 30; ++down) {
    VectorXd next = F;
    VectorXd Fn;
    if (!step(next, Fn)) break;
    const double gain = (best - next).maxCoeff();
    best = next;
    F = Fn;
    if (gain <= 1e-3 * best.cwiseAbs().maxCoeff()) break;
  }
  return down;
}

/// The method line of a policy-iteration set: `used` + 1 policies solved, `used` LP sweeps at
/// their fixed points (the last policy's is not swept, decision 174), after k fixed-point
/// iterations (decision 157).
std::string policyMethod(const std::string& what, int used, int k) {
  return what + " (" + std::to_string(used + 1) + " rounds, " + std::to_string(used) + " LP sweeps) after " +
         std::to_string(k) + " fixed-point iterations";
}

/// The method line of an extrapolated outer bound (factor f after k fixed-point iterations).
std::string extrapolationMethod(double f, int k, int down) {
  return "extrapolated outer bound x" + std::to_string(f).substr(0, 4) + " after " + std::to_string(k) +
         " fixed-point iterations, " + std::to_string(down) + " downward steps";
}

/// The rounds of policy iteration, shared by the common and the per-node schemes: `solve(start, x)`
/// is the least fixed point of the current multipliers from `start` (false: none), `evaluate(x)`
/// maps x and keeps the multipliers at x pending (false: an LP failed), `adopt()` makes them
/// current. Keeps the best x by Σ_j x_j / floor_j (x floored there first); stops when a round
/// improves it by less than a relative 1e-5 (decision 171; 1e-6 before).
template <class Solve, class Evaluate, class Adopt>
bool policyRounds(int rounds, const VectorXd& c_start, const VectorXd& floor, const Solve& solve,
                  const Evaluate& evaluate, const Adopt& adopt, VectorXd& c_out, int& used) {
  bool have = false;
  double best = kInf;
  VectorXd start = c_start;
  for (used = 0; used < rounds; ++used) {
    VectorXd x;
    if (!solve(start, x)) break;
    x = x.cwiseMax(floor);
    double val = 0.0;
    for (Index j = 0; j < x.size(); ++j) val += x[j] / floor[j];
    const bool improved = val < best * (1.0 - 1e-5);
    // The last round (no improvement by 1e-5) needs no multipliers at x: its x is kept when
    // smaller without its LP sweep; the caller's LP check and proof of the set follow (decision 174).
    if (!improved) {
      if (val < best) {
        best = val;
        c_out = x;
        have = true;
      }
      break;
    }
    if (!evaluate(x)) break;
    if (val < best) {
      best = val;
      c_out = x;
      have = true;
    }
    adopt();
    start = x;
  }
  return have;
}

/// Policy iteration on the dual multipliers (docs/decisions.md): for fixed multipliers λ_k ≥ 0 with
/// Tᵀλ_k = Φᵀt_j (objective k of row j, node i), every c with λ_kᵀc + h_{W_i}(t_j) ≤ c_j is RPI by weak
/// duality, and the least such c (leastFixedPoint) is computed exactly. New multipliers at that c
/// give a smaller feasible c. Returns false when the first policy admits no solution.
bool policyIteration(const ObjectiveSet& o, const MatrixXd& T, const std::vector<VectorXd>& w,
                     GlpkLpSolver::SparseDuals duals, int rounds, const VectorXd& c_start, core::LpSolver& lp,
                     VectorXd& c_out, int& used) {
  const Index r = T.rows();
  VectorXd cmin = VectorXd::Constant(r, -kInf);
  for (const VectorXd& wi : w) cmin = cmin.cwiseMax(wi);
  GlpkLpSolver::SparseDuals next;
  return policyRounds(
      rounds, c_start, cmin,
      [&](const VectorXd& start, VectorXd& x) { return leastFixedPoint(o, sparseRowsOf(duals), w, r, start, x); },
      [&](const VectorXd& x) {
        VectorXd F;
        return mapF(o, T, x, w, lp, F, &next);
      },
      [&] { std::swap(duals, next); }, c_out, used);
}

}  // namespace

std::vector<MatrixXd> closedLoops(const NodeLdi& ldi, const MatrixXd& K) {
  std::vector<MatrixXd> out;
  out.reserve(ldi.vertices.size());
  for (const JacobianVertex& v : ldi.vertices) out.emplace_back(v.A - v.B * K);
  return out;
}

core::Box modelMismatchBox(const NodeLdi& ldi, const core::Box& X, const core::Box& U, bool nominal_only) {
  const Index n = ldi.A_nominal.rows();
  TUBEWALK_DEMAND(X.dim() == n && U.dim() == ldi.B_nominal.cols(), "modelMismatchBox: sizes");
  const core::Box XU(
      (VectorXd(n + U.dim()) << X.lower, U.lower).finished(),
      (VectorXd(n + U.dim()) << X.upper, U.upper).finished());
  core::Box out(VectorXd::Zero(n), VectorXd::Zero(n));
  std::vector<MatrixXd> refs;  // [A' B'] the prediction may use
  if (nominal_only || ldi.vertices.empty()) {
    MatrixXd AB(n, n + U.dim());
    AB << ldi.A_nominal, ldi.B_nominal;
    refs.push_back(AB);
  } else {
    for (const auto& w : ldi.vertices) {
      MatrixXd AB(n, n + U.dim());
      AB << w.A, w.B;
      refs.push_back(AB);
    }
  }
  for (const auto& v : ldi.vertices) {
    MatrixXd ABv(n, n + U.dim());
    ABv << v.A, v.B;
    for (const MatrixXd& ref : refs) {
      const MatrixXd D = ABv - ref;
      for (Index r = 0; r < n; ++r) {
        const VectorXd d = D.row(r).transpose();
        out.upper[r] = std::max(out.upper[r], XU.support(d));
        out.lower[r] = std::min(out.lower[r], -XU.support(-d));
      }
    }
  }
  return out;
}

namespace {

/// Entry bounds [lo, hi] of the discrete Jacobian [A B] over a box (interval forward mode).
struct EntryBounds {
  MatrixXd lo, hi;  ///< n × (n + m)
};

EntryBounds jacobianBounds(const core::DiscreteModel& map, const core::Box& xs, const core::Box& us,
                           const MatrixXd* correction = nullptr) {
  const JacobianEnclosure e = intervalEnclosure(map, xs, us, false);
  const Index n = e.A_lower.rows(), m = e.B_lower.cols();
  EntryBounds b{MatrixXd(n, n + m), MatrixXd(n, n + m)};
  b.lo << e.A_lower, e.B_lower;
  b.hi << e.A_upper, e.B_upper;
  if (correction != nullptr && correction->size() > 0) {
    MatrixXd clo, chi;
    correctionBounds(map, *correction, xs, us, clo, chi);
    b.lo += clo;
    b.hi += chi;
  }
  return b;
}

}  // namespace

core::Box localModelMismatchBox(const core::DiscreteModel& map, const core::Box& ref_states, const core::Box& ref_inputs,
                                const core::Box& state_error, const core::Box& input_limits, const core::Box& Xbar,
                                const core::Box& Ubar, int max_boxes, LocalMismatchInfo* info,
                                const MatrixXd* correction, const core::Box* input_deviation) {
  const Index n = map.stateDim(), m = map.inputDim();
  TUBEWALK_DEMAND(ref_states.dim() == n && state_error.dim() == n && Xbar.dim() == n, "localModelMismatchBox: state sizes");
  TUBEWALK_DEMAND(ref_inputs.dim() == m && input_limits.dim() == m && Ubar.dim() == m, "localModelMismatchBox: input sizes");
  TUBEWALK_DEMAND(max_boxes >= 1, "localModelMismatchBox: max_boxes >= 1");
  const Index q = n + m;
  // The reference box R = ref_states × ref_inputs and the deviation of one step: Δx ∈ ΔX, the
  // applied input anywhere in U (it is saturated to U), so the segment of the mean-value theorem
  // lies in (x_ref ⊕ ΔX) × U.
  VectorXd lo(q), hi(q), dev_lo(q), dev_hi(q);
  lo << ref_states.lower, ref_inputs.lower;
  hi << ref_states.upper, ref_inputs.upper;
  dev_lo << state_error.lower, VectorXd::Zero(m);
  dev_hi << state_error.upper, VectorXd::Zero(m);
  auto refBox = [&](const VectorXd& a, const VectorXd& b, core::Box& xs, core::Box& us) {
    xs = core::Box(a.head(n), b.head(n));
    us = core::Box(a.tail(m), b.tail(m));
  };
  // Which coordinates the Jacobian depends on over R (in interval arithmetic): fixing the
  // coordinate at its centre must change the enclosure over the whole segment box.
  core::Box fx, fu;
  refBox(lo, hi, fx, fu);
  const EntryBounds full = jacobianBounds(map, fx, fu, correction);
  auto depends = [&](Index c) {
    VectorXd a = lo, b = hi;
    a[c] = b[c] = 0.5 * (lo[c] + hi[c]);
    core::Box sx, su;
    refBox(a, b, sx, su);
    const EntryBounds fixed = jacobianBounds(map, sx, su, correction);
    return !((fixed.lo - full.lo).cwiseAbs().maxCoeff() <= 1e-15 && (fixed.hi - full.hi).cwiseAbs().maxCoeff() <= 1e-15);
  };
  // Pieces of a quarter of the deviation of that coordinate (states) or 1/16 of the range (inputs);
  // the finest split halved until the budget holds.
  const std::vector<int> pieces = detail::splitPieces(lo, hi, max_boxes, depends, [&](Index c) {
    return c < n ? std::max(dev_hi[c] - dev_lo[c], 1e-12) / 4.0 : (hi[c] - lo[c]) / 16.0;
  });
  const long count = detail::boxCount(pieces);
  core::Box out(VectorXd::Zero(n), VectorXd::Zero(n));
  VectorXd xi_lo(q), xi_hi(q);
  xi_lo << Xbar.lower, Ubar.lower;
  xi_hi << Xbar.upper, Ubar.upper;
  double worst_entry = 0.0;
  // Sub-boxes in parallel (decision 104); each writes its own column, reduced in order below.
  MatrixXd part_lo(n, count), part_hi(n, count);
  VectorXd part_worst(count);
  detail::parallelFor(count, [&](long s) {
    VectorXd a, b;
    detail::subBox(s, pieces, lo, hi, a, b);
    core::Box rx, ru;
    refBox(a, b, rx, ru);
    // With a plant correction the design map's part and the correction's part are bounded
    // apart: the correction's input term changes by exactly C_u (u − u_ref), u − u_ref ∈ s·ΔU.
    const bool split = correction != nullptr && correction->size() > 0 && input_deviation != nullptr &&
                       input_deviation->dim() == m;
    const EntryBounds Jr = jacobianBounds(map, rx, ru, split ? nullptr : correction);  // J at the reference
    MatrixXd prlo, prhi;
    if (split) correctionBounds(map, *correction, rx, ru, prlo, prhi, kCorrectionParameters);
    // J̄ − J_ref = ∫₀¹ (J(ξ_ref + sΔ) − J_ref) ds: on s ∈ [s_k, s_{k+1}] the point lies in the
    // sub-box ⊕ s_{k+1}·(ΔX × U − u_ref), so the mean is bounded by the weighted sum of the piece
    // bounds (about half of the one-piece bound for a Lipschitz Jacobian).
    MatrixXd dlo = MatrixXd::Zero(n, q), dhi = MatrixXd::Zero(n, q);
    for (int k = 0; k < kSegmentPieces; ++k) {
      const double s1 = static_cast<double>(k + 1) / kSegmentPieces;
      core::Box sx(a.head(n) + s1 * dev_lo.head(n), b.head(n) + s1 * dev_hi.head(n)), su = input_limits;
      if (input_deviation != nullptr && input_deviation->dim() == m) {
        // The applied input stays within ΔU of u_ref (the tightening keeps it there, W assumes it):
        // the segment's input lies in the reference sub-box ⊕ s·ΔU, inside U.
        su = core::Box((a.tail(m) + s1 * input_deviation->lower).cwiseMax(input_limits.lower),
                       (b.tail(m) + s1 * input_deviation->upper).cwiseMin(input_limits.upper));
        for (Index c = 0; c < m; ++c)
          if (!(su.lower[c] <= su.upper[c])) su.lower[c] = su.upper[c] = std::clamp(0.5 * (a[n + c] + b[n + c]), input_limits.lower[c], input_limits.upper[c]);
      }
      const EntryBounds Js = jacobianBounds(map, sx, su, split ? nullptr : correction);
      dlo += (Js.lo - Jr.hi) / kSegmentPieces;
      dhi += (Js.hi - Jr.lo) / kSegmentPieces;
      if (split) {
        MatrixXd pslo, pshi, culo, cuhi;
        correctionBounds(map, *correction, sx, su, pslo, pshi, kCorrectionParameters);
        const core::Box du(s1 * input_deviation->lower, s1 * input_deviation->upper);  // 0 ∈ ΔU
        correctionBounds(map, *correction, sx, du, culo, cuhi, kCorrectionInputs);
        dlo += (pslo - prhi + culo) / kSegmentPieces;
        dhi += (pshi - prlo + cuhi) / kSegmentPieces;
      }
    }
    part_worst[s] = std::max(dlo.cwiseAbs().maxCoeff(), dhi.cwiseAbs().maxCoeff());
    for (Index row = 0; row < n; ++row) {
      double wl = 0.0, wh = 0.0;  // interval Σ_c [dlo, dhi]_c · [ξ̄_lo, ξ̄_hi]_c
      for (Index c = 0; c < q; ++c) {
        const double p1 = detail::boundProduct(dlo(row, c), xi_lo[c]), p2 = detail::boundProduct(dlo(row, c), xi_hi[c]);
        const double p3 = detail::boundProduct(dhi(row, c), xi_lo[c]), p4 = detail::boundProduct(dhi(row, c), xi_hi[c]);
        wl += std::min(std::min(p1, p2), std::min(p3, p4));
        wh += std::max(std::max(p1, p2), std::max(p3, p4));
      }
      part_lo(row, s) = wl;
      part_hi(row, s) = wh;
    }
  });
  for (long s = 0; s < count; ++s) {
    worst_entry = std::max(worst_entry, part_worst[s]);
    for (Index row = 0; row < n; ++row) {
      detail::hullLower(out.lower[row], part_lo(row, s));
      detail::hullUpper(out.upper[row], part_hi(row, s));
    }
  }
  // Outward rounding of the accumulated sums (a few ulps of the magnitudes involved).
  for (Index row = 0; row < n; ++row) {
    const double pad = 1e-14 * (1.0 + std::max(std::abs(out.lower[row]), std::abs(out.upper[row])));
    out.lower[row] -= pad;
    out.upper[row] += pad;
  }
  if (info != nullptr) {
    info->boxes = count;
    info->pieces = pieces;
    info->worst_entry = worst_entry;
  }
  return out;
}

core::Box sampledDiscretizationErrorChange(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                           const core::Box& ref_states, const core::Box& ref_inputs,
                                           const core::Box& state_error, const core::Box& input_deviation,
                                           const core::Box& input_limits, int samples, unsigned seed,
                                           const std::vector<bool>& angle_states) {
  const Index n = ref_states.dim(), m = ref_inputs.dim();
  core::Box out(VectorXd::Zero(n), VectorXd::Zero(n));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto draw = [&](const core::Box& b, VectorXd& v) {
    for (Index i = 0; i < b.dim(); ++i) v[i] = b.lower[i] + uni(rng) * (b.upper[i] - b.lower[i]);
  };
  VectorXd xr(n), ur(m), dx(n), du(m);
  for (int s = 0; s < samples; ++s) {
    draw(ref_states, xr);
    draw(ref_inputs, ur);
    draw(state_error, dx);
    draw(input_deviation, du);
    const VectorXd x = xr + dx;
    const VectorXd u = (ur + du).cwiseMax(input_limits.lower).cwiseMin(input_limits.upper);
    VectorXd d = (plant.step(x, u) - design_map.step(x, u)) - (plant.step(xr, ur) - design_map.step(xr, ur));
    for (Index i = 0; i < n; ++i) {
      if (static_cast<std::size_t>(i) < angle_states.size() && angle_states[static_cast<std::size_t>(i)])
        d[i] = core::wrapAngle(d[i]);
      out.lower[i] = std::min(out.lower[i], d[i]);
      out.upper[i] = std::max(out.upper[i], d[i]);
    }
  }
  out.lower *= 1.1;  // a sample bound, widened by 10 % (decision 30): still not sound
  out.upper *= 1.1;
  return out;
}

core::Box sampledDiscretizationError(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                     const core::Box& X, const core::Box& U, int samples, unsigned seed,
                                     const std::vector<bool>& angle_states) {
  const Index n = X.dim();
  core::Box out(VectorXd::Zero(n), VectorXd::Zero(n));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  VectorXd x(n), u(U.dim());
  for (int s = 0; s < samples; ++s) {
    for (Index i = 0; i < n; ++i) x[i] = X.lower[i] + uni(rng) * (X.upper[i] - X.lower[i]);
    for (Index i = 0; i < U.dim(); ++i) u[i] = U.lower[i] + uni(rng) * (U.upper[i] - U.lower[i]);
    VectorXd d = plant.step(x, u) - design_map.step(x, u);
    for (Index i = 0; i < n; ++i) {
      if (static_cast<std::size_t>(i) < angle_states.size() && angle_states[static_cast<std::size_t>(i)])
        d[i] = core::wrapAngle(d[i]);
      out.lower[i] = std::min(out.lower[i], d[i]);
      out.upper[i] = std::max(out.upper[i], d[i]);
    }
  }
  // A sample bound: widen by 10 % of each side (docs/decisions.md), it is still not sound.
  out.lower *= 1.1;
  out.upper *= 1.1;
  return out;
}

MatrixXd templateDirections(Index n, const std::vector<MatrixXd>& gains, const std::vector<MatrixXd>& penalties,
                            const std::vector<VectorXd>& extra) {
  std::vector<VectorXd> dirs;
  auto add = [&](const VectorXd& d) {
    const double nrm = d.norm();
    if (!(nrm > 1e-12) || !d.allFinite()) return;
    const VectorXd u = d / nrm;
    for (const VectorXd& e : dirs)
      if (std::abs(e.dot(u)) > 1.0 - 1e-9) return;
    dirs.push_back(u);
  };
  for (Index i = 0; i < n; ++i) add(VectorXd::Unit(n, i));
  for (const MatrixXd& K : gains)
    for (Index r = 0; r < K.rows(); ++r) add(K.row(r).transpose());
  for (const MatrixXd& P : penalties) {
    if (P.rows() != n) continue;
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (P + P.transpose()));
    for (Index c = 0; c < n; ++c) add(es.eigenvectors().col(c));
  }
  // Normals of the ellipsoid {xᵀ P̄ x ≤ 1} of the mean penalty at the points P̄^-½ u for
  // u ∈ {e_i, (e_i ± e_j)/√2}: a polyhedral approximation of the Lyapunov level set, which the
  // template needs for slow closed loops (docs/decisions.md).
  if (!penalties.empty() && penalties.front().rows() == n) {
    MatrixXd Pm = MatrixXd::Zero(n, n);
    for (const MatrixXd& P : penalties)
      if (P.rows() == n) Pm += P / P.norm();
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (Pm + Pm.transpose()));
    if (es.eigenvalues().minCoeff() > 0.0) {
      const MatrixXd S = es.operatorSqrt();
      for (Index i = 0; i < n; ++i) {
        add(S.col(i));
        for (Index j = i + 1; j < n; ++j) {
          add(S.col(i) + S.col(j));
          add(S.col(i) - S.col(j));
        }
      }
    }
  }
  for (const VectorXd& d : extra)
    if (d.size() == n) add(d);
  MatrixXd T(2 * static_cast<Index>(dirs.size()), n);
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    T.row(static_cast<Index>(2 * k)) = dirs[k].transpose();
    T.row(static_cast<Index>(2 * k + 1)) = -dirs[k].transpose();
  }
  return T;
}

double rpiViolation(const core::HPolytope& S, const std::vector<std::vector<MatrixXd>>& closed_loops,
                    const std::vector<VectorXd>& w_support, core::LpSolver& lp) {
  const ObjectiveSet o = buildObjectives(S.H, closed_loops);
  VectorXd F;
  if (!mapF(o, S.H, S.h, w_support, lp, F)) return kInf;
  return (F - S.h).maxCoeff();
}

double detail::rpiViolationWithMultipliers(const core::HPolytope& S, const std::vector<std::vector<MatrixXd>>& closed_loops,
                                           const std::vector<VectorXd>& w_support, core::LpSolver& lp,
                                           QueryMultipliers& y, const VectorXd* row_scale) {
  TUBEWALK_DEMAND(row_scale == nullptr || row_scale->size() == S.rows(), "rpiViolationWithMultipliers: row scales");
  y.clear();
  std::vector<int> source;
  const ObjectiveSet o = buildObjectives(S.H, closed_loops, &source);
  const bool glpk = dynamic_cast<GlpkLpSolver*>(&lp) != nullptr;
  GlpkLpSolver::SparseDuals d;
  VectorXd F;  // mapF asks maximizeBatch for the same values with or without multipliers
  if (!mapF(o, S.H, S.h, w_support, lp, F, glpk ? &d : nullptr)) return kInf;
  if (glpk && d.rows == o.C.rows()) {
    // Queries in rpiCheckInflated's order (row r, node i, loop v); `source` is in (i, r, v) order.
    const Index r = S.rows();
    std::vector<std::size_t> node_first(closed_loops.size() + 1, 0);
    for (std::size_t i = 0; i < closed_loops.size(); ++i)
      node_first[i + 1] = node_first[i] + static_cast<std::size_t>(r) * closed_loops[i].size();
    for (Index j = 0; j < r; ++j)
      for (std::size_t i = 0; i < closed_loops.size(); ++i)
        for (std::size_t v = 0; v < closed_loops[i].size(); ++v) {
          const auto k = static_cast<std::size_t>(source[node_first[i] + static_cast<std::size_t>(j) * closed_loops[i].size() + v]);
          std::vector<std::pair<int, double>> yk;
          for (int e = d.start[k]; e < d.start[k + 1]; ++e) {
            const int q = d.index[static_cast<std::size_t>(e)];
            const double yq = d.values[static_cast<std::size_t>(e)];
            yk.emplace_back(q, row_scale != nullptr ? yq * (*row_scale)[q] / (*row_scale)[j] : yq);
          }
          y.push_back(std::move(yk));
        }
  }
  if (row_scale != nullptr) return ((F - S.h).array() / row_scale->array()).maxCoeff();
  return (F - S.h).maxCoeff();
}

bool detail::normalisedRowScales(const core::HPolytope& S, const core::HPolytope& Z, VectorXd& s) {
  if (Z.rows() != S.rows() || Z.dim() != S.dim()) return false;
  s.resize(S.rows());
  for (Index r = 0; r < S.rows(); ++r) {
    const double nrm = S.H.row(r).norm();  // removeRedundantRows' normalisation, the same expressions
    if (!(nrm > 0.0) || !std::isfinite(nrm)) return false;
    const VectorXd fr = S.H.row(r).transpose() / nrm;
    if (fr != Z.H.row(r).transpose() || S.h[r] / nrm != Z.h[r]) return false;
    s[r] = nrm;
  }
  return true;
}

RpiResult templateRpi(const MatrixXd& T, const std::vector<std::vector<MatrixXd>>& closed_loops,
                      const std::vector<VectorXd>& w_support, int max_iterations, double mu_target,
                      core::LpSolver& lp) {
  TUBEWALK_DEMAND(closed_loops.size() == w_support.size() && !closed_loops.empty(), "templateRpi: node lists");
  RpiResult r;
  const ObjectiveSet o = buildObjectives(T, closed_loops);
  VectorXd c = VectorXd::Constant(T.rows(), -kInf);
  double hmin = kInf;
  for (const VectorXd& w : w_support) {
    TUBEWALK_DEMAND(w.size() == T.rows(), "templateRpi: w_support size");
    c = c.cwiseMax(w);
    hmin = std::min(hmin, w.minCoeff());
  }
  if (!(hmin > 0.0)) {
    r.message = "disturbance support h_W(t_j) = " + std::to_string(hmin) +
                " ≤ 0 for some template row: W must contain 0 in its interior for the inflation";
    return r;
  }
  VectorXd F;
  GlpkLpSolver::SparseDuals duals;
  const bool have_duals = dynamic_cast<GlpkLpSolver*>(&lp) != nullptr;
  detail::GroupMaxBatch gm;  // the bounded row maxima of the iterations that need no multipliers
  bool stopped = false;
  // Outer certificate from an extrapolated limit: the increasing iteration converges
  // geometrically (rate ρ_j per row), so c∞ ≈ c_k + Δ_k ρ/(1 − ρ); a slightly inflated c∞ with
  // F(c) ≤ c is RPI (checked by LP), and F is monotone, so downward steps F(c), F(F(c)), … stay
  // RPI and approach the fixed point from above.
  VectorXd c_prev, d_prev;
  auto tryExtrapolated = [&](int k) -> bool {
    if (c_prev.size() != c.size() || d_prev.size() != c.size()) return false;
    const VectorXd d = c - c_prev;
    VectorXd lim = c;
    for (Index j = 0; j < c.size(); ++j) {
      double rho = d_prev[j] > 1e-300 ? d[j] / d_prev[j] : 0.0;
      rho = std::clamp(rho, 0.0, 0.995);
      lim[j] = c[j] + d[j] * rho / (1.0 - rho);
    }
    for (double f : {1.02, 1.05, 1.1, 1.2, 1.4, 1.7}) {
      VectorXd cand = f * lim;
      if (!mapF(o, T, cand, w_support, lp, F, nullptr, &gm)) return false;
      if ((F - cand).maxCoeff() > 0.0) continue;
      // Certified RPI; tighten by downward steps while each stays certified.
      VectorXd best = cand;
      const int down = downwardSteps(best, F, [&](const VectorXd& next, VectorXd& Fn) {
        return mapF(o, T, next, w_support, lp, Fn, nullptr, &gm) && (Fn - next).maxCoeff() <= 0.0;
      });
      r.method = extrapolationMethod(f, k, down);
      r.iterations = k;
      r.tau = 0.0;
      r.mu = f - 1.0;
      r.set = core::HPolytope(T, best);
      r.worst_violation = rpiViolation(r.set, closed_loops, w_support, lp);
      r.certified = r.worst_violation <= 0.0;
      if (r.certified) return true;
    }
    return false;
  };
  for (int k = 0; k < max_iterations; ++k) {
    if (k > 0 && (k == 15 || k == 30 || k % 60 == 0) && tryExtrapolated(k)) return r;
    if ((k == kPolicyFirst || k == kPolicySwitch) && have_duals) {
      // Slow or divergent fixed-point iteration: try policy iteration from the current duals (at
      // iteration 10, and again at 20 when the duals of iteration 10 gave no certified set).
      VectorXd cp;
      int used = 0;
      if (policyIteration(o, T, w_support, std::move(duals), 50, c, lp, cp, used)) {  // refilled at 19 if needed
        r.method = policyMethod("policy iteration", used, k);
        r.iterations = k + used + 1;
        r.tau = 0.0;
        r.mu = 1e-6;
              r.set = core::HPolytope(T, (1.0 + r.mu) * cp);
        r.worst_violation = rpiViolation(r.set, closed_loops, w_support, lp);
        r.certified = r.worst_violation <= 0.0;
        if (r.certified) return r;
      }
    }
    // The multipliers are used only by the policy iteration of the next iteration (10 or 20): only
    // then are they asked for (decision 153; since decision 166 in compressed rows, no longer the
    // dense objectives × rows matrix of 100 MB on the three-node problem).
    const bool want_duals = have_duals && (k + 1 == kPolicyFirst || k + 1 == kPolicySwitch);
    // The sweep with multipliers starts each objective from the basis the bounded iterations kept
    // for it (decision 158), instead of from its block neighbour's.
    if (want_duals) static_cast<GlpkLpSolver&>(lp).seedBases(T, o.C, gm.bases(o.C));
    if (!mapF(o, T, c, w_support, lp, F, want_duals ? &duals : nullptr, &gm)) {
      r.message = "LP failed or unbounded in the RPI iteration " + std::to_string(k);
      r.iterations = k;
      return r;
    }
    r.iterations = k + 1;
    r.tau = std::max(0.0, (F - c).maxCoeff());
    core::reportProgress("tube sets: RPI iteration " + std::to_string(k + 1) + "/" + std::to_string(max_iterations) +
                         ", tau = " + core::shortNumber(r.tau) + " (min h_W " + core::shortNumber(hmin) + ")");
    // Once per iteration: since decision 154 an iteration may solve no LP at all (every
    // objective bounded by its cached basis), so the LPs' own budget checks are not enough.
    core::checkBudget("tube sets: RPI iteration");
    if (settled(r.tau, hmin, mu_target)) {
      stopped = true;
      break;
    }
    advance(c, F, c_prev, d_prev);
  }
  if (!stopped && tryExtrapolated(max_iterations)) return r;
  if (!stopped) {
    if (r.tau >= hmin) {
      r.message = "RPI iteration did not settle in " + std::to_string(max_iterations) +
                  " iterations (tau = " + std::to_string(r.tau) + " ≥ min h_W = " + std::to_string(hmin) + ")";
      return r;
    }
  }
  r.method = "fixed-point iteration with certified inflation";
  // Certified inflation with a 2 % safety factor so that the LP check has strict slack.
  r.mu = r.tau > 0.0 ? 1.02 * r.tau / (hmin - r.tau) + 1e-12 : 0.0;
  r.set = core::HPolytope(T, (1.0 + r.mu) * c);
  r.worst_violation = rpiViolation(r.set, closed_loops, w_support, lp);
  r.certified = r.worst_violation <= 0.0;
  if (!r.certified)
    r.message = "LP check of F(c*) <= c* failed by " + std::to_string(r.worst_violation);
  else if (!stopped)
    r.message = "iteration budget reached; inflation mu = " + std::to_string(r.mu);
  return r;
}

namespace {

/// The per-node map F of templateRpiPerNode on stacked offsets c = (c_0, …, c_{N−1}) (N·r):
/// F_j = max over in-edges (i, j) of [max_v h_{Z_i}(Φ_{i,v}ᵀ t_r) + h_{W_i}(t_r)], Z_i = {T e ≤ c_i}.
/// Nodes without a predecessor get their own h_{W_j}(T) (only the start can be there). Returns
/// false when an LP failed or was unbounded.
struct PerNodeMap {
  const MatrixXd& T;
  const std::vector<ObjectiveSet>& objs;  ///< per node i: Φ_{i,v}ᵀ t_r
  const std::vector<VectorXd>& w;         ///< per node i: h_{W_i}(t_r)
  const std::vector<std::vector<int>>& preds;
  std::vector<GlpkLpSolver>* glpk;        ///< one per node (own basis cache), or null
  core::LpSolver& lp;

  /// With `duals` (GLPK only): per node i the optimal multipliers of its objectives (rows of objs[i].C).
  bool operator()(const VectorXd& c, VectorXd& F, std::vector<MatrixXd>* duals = nullptr) const {
    const Index r = T.rows();
    const std::size_t N = w.size();
    if (duals != nullptr) duals->resize(N);
    MatrixXd G(r, static_cast<Index>(N));  // G(r, i) = max_v h_{Z_i}(Φ_{i,v}ᵀ t_r)
    for (std::size_t i = 0; i < N; ++i) {
      const VectorXd ci = c.segment(static_cast<Index>(i) * r, r);
      if (duals != nullptr) (*duals)[i] = MatrixXd::Zero(objs[i].C.rows(), r);
      const VectorXd vals = glpk != nullptr ? (*glpk)[i].maximizeBatch(objs[i].C, T, ci, duals != nullptr ? &(*duals)[i] : nullptr)
                                            : maximizeRows(lp, objs[i].C, T, ci);
      G.col(static_cast<Index>(i)).setConstant(-kInf);
      for (Index k = 0; k < vals.size(); ++k) {
        if (!std::isfinite(vals[k])) return false;
        double& g = G(objs[i].row[static_cast<std::size_t>(k)], static_cast<Index>(i));
        g = std::max(g, vals[k]);
      }
    }
    F.resize(static_cast<Index>(N) * r);
    for (std::size_t j = 0; j < N; ++j) {
      auto Fj = F.segment(static_cast<Index>(j) * r, r);
      if (preds[j].empty()) {
        Fj = w[j];
        continue;
      }
      Fj.setConstant(-kInf);
      for (int i : preds[j]) Fj = Fj.cwiseMax(G.col(i) + w[static_cast<std::size_t>(i)]);
    }
    return true;
  }
};

std::vector<std::vector<int>> predecessorsOf(const std::vector<std::vector<int>>& successors) {
  std::vector<std::vector<int>> preds(successors.size());
  for (std::size_t i = 0; i < successors.size(); ++i)
    for (int j : successors[i]) {
      TUBEWALK_DEMAND(j >= 0 && static_cast<std::size_t>(j) < successors.size(), "per-node RPI: successor index");
      auto& pj = preds[static_cast<std::size_t>(j)];
      if (std::find(pj.begin(), pj.end(), static_cast<int>(i)) == pj.end()) pj.push_back(static_cast<int>(i));
    }
  return preds;
}

/// Policy iteration of decision 103 on the stacked offsets (sets.tube: per_node): for fixed
/// multipliers λ_k ≥ 0 of node i's objectives (Tᵀλ_k = Φ_{i,v}ᵀ t_r), every c with
/// c_{j,r} ≥ λ_kᵀ c_i + h_{W_i}(t_r) on every edge (i, j) is RPI along the edges by weak duality; the
/// least such c is the least fixed point of a max-affine map on ℝ^{N·r}, solved by leastFixedPoint
/// on the lifted objective set (one lifted objective per edge and objective of its source; a node
/// without in-edge keeps the constant h_{W_j}). New multipliers at that c give a smaller one.
bool policyIterationPerNode(const PerNodeMap& map, const std::vector<std::vector<int>>& preds,
                            std::vector<MatrixXd> duals, int rounds, const VectorXd& c_start, const VectorXd& c_floor,
                            VectorXd& c_out, int& used) {
  const Index r = map.T.rows();
  const std::size_t N = map.w.size();
  const Index R = static_cast<Index>(N) * r;
  // Lifted weights: w_l[i][(j, q)] = h_{W_i}(t_q) for every j (the objective's node picks i).
  std::vector<VectorXd> wl(N, VectorXd(R));
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j) wl[i].segment(static_cast<Index>(j) * r, r) = map.w[i];
  auto lift = [&](const std::vector<MatrixXd>& d, ObjectiveSet& o, MatrixXd& D) {
    Index K = 0;
    for (std::size_t j = 0; j < N; ++j) {
      if (preds[j].empty()) K += r;
      for (int i : preds[j]) K += map.objs[static_cast<std::size_t>(i)].C.rows();
    }
    o.C = MatrixXd::Zero(K, 1);
    o.node.assign(static_cast<std::size_t>(K), 0);
    o.row.assign(static_cast<std::size_t>(K), 0);
    D = MatrixXd::Zero(K, R);
    Index q = 0;
    for (std::size_t j = 0; j < N; ++j) {
      if (preds[j].empty())
        for (Index rr = 0; rr < r; ++rr, ++q) {
          o.node[static_cast<std::size_t>(q)] = static_cast<int>(j);
          o.row[static_cast<std::size_t>(q)] = static_cast<int>(static_cast<Index>(j) * r + rr);
        }
      for (int i : preds[j]) {
        const ObjectiveSet& oi = map.objs[static_cast<std::size_t>(i)];
        for (Index k = 0; k < oi.C.rows(); ++k, ++q) {
          o.node[static_cast<std::size_t>(q)] = i;
          o.row[static_cast<std::size_t>(q)] = static_cast<int>(static_cast<Index>(j) * r + oi.row[static_cast<std::size_t>(k)]);
          D.block(q, static_cast<Index>(i) * r, 1, r) = d[static_cast<std::size_t>(i)].row(k);
        }
      }
    }
  };
  std::vector<MatrixXd> next;
  return policyRounds(
      rounds, c_start, c_floor,
      [&](const VectorXd& start, VectorXd& x) {
        ObjectiveSet o;
        MatrixXd D;
        lift(duals, o, D);
        return leastFixedPoint(o, D.sparseView(0.0, 0.0), wl, R, start, x);
      },
      [&](const VectorXd& x) {
        VectorXd F;
        return map(x, F, &next);
      },
      [&] { duals.swap(next); }, c_out, used);  // swap: both keep their memory (no 100 MB re-allocation per round)
}

}  // namespace

double rpiViolationPerNode(const MatrixXd& T, const std::vector<VectorXd>& offsets,
                           const std::vector<std::vector<MatrixXd>>& closed_loops, const std::vector<VectorXd>& w_support,
                           const std::vector<std::vector<int>>& successors, core::LpSolver& lp) {
  const std::size_t N = offsets.size();
  TUBEWALK_DEMAND(closed_loops.size() == N && w_support.size() == N && successors.size() == N, "rpiViolationPerNode: sizes");
  std::vector<ObjectiveSet> objs;
  for (std::size_t i = 0; i < N; ++i) objs.push_back(buildObjectives(T, {closed_loops[i]}));
  const auto preds = predecessorsOf(successors);
  const Index r = T.rows();
  VectorXd c(static_cast<Index>(N) * r), F;
  for (std::size_t i = 0; i < N; ++i) c.segment(static_cast<Index>(i) * r, r) = offsets[i];
  PerNodeMap map{T, objs, w_support, preds, nullptr, lp};
  if (!map(c, F)) return kInf;
  double worst = -kInf;
  for (std::size_t j = 0; j < N; ++j)  // only nodes with an in-edge carry a condition
    if (!preds[j].empty())
      worst = std::max(worst, (F.segment(static_cast<Index>(j) * r, r) - c.segment(static_cast<Index>(j) * r, r)).maxCoeff());
  return worst;
}

PerNodeRpiResult templateRpiPerNode(const MatrixXd& T, const std::vector<std::vector<MatrixXd>>& closed_loops,
                                    const std::vector<VectorXd>& w_support, const std::vector<std::vector<int>>& successors,
                                    int max_iterations, double mu_target, core::LpSolver& lp) {
  const std::size_t N = closed_loops.size();
  TUBEWALK_DEMAND(N > 0 && w_support.size() == N && successors.size() == N, "templateRpiPerNode: node lists");
  PerNodeRpiResult res;
  const Index r = T.rows();
  std::vector<ObjectiveSet> objs;
  for (std::size_t i = 0; i < N; ++i) objs.push_back(buildObjectives(T, {closed_loops[i]}));
  const auto preds = predecessorsOf(successors);
  std::vector<GlpkLpSolver> glpks;
  if (dynamic_cast<GlpkLpSolver*>(&lp) != nullptr) glpks.resize(N);
  PerNodeMap map{T, objs, w_support, preds, glpks.empty() ? nullptr : &glpks, lp};
  // c⁰_j = max over in-edges (i, j) of h_{W_i}(T); the inflation needs min over those > 0.
  VectorXd c(static_cast<Index>(N) * r);
  double hmin = kInf;
  for (std::size_t j = 0; j < N; ++j) {
    auto cj = c.segment(static_cast<Index>(j) * r, r);
    TUBEWALK_DEMAND(w_support[j].size() == r, "templateRpiPerNode: w_support size");
    if (preds[j].empty()) {
      cj = w_support[j];
    } else {
      cj.setConstant(-kInf);
      for (int i : preds[j]) cj = cj.cwiseMax(w_support[static_cast<std::size_t>(i)]);
    }
    hmin = std::min(hmin, cj.minCoeff());
  }
  for (std::size_t i = 0; i < N; ++i) hmin = std::min(hmin, w_support[i].minCoeff());
  auto split = [&](const VectorXd& v) {
    std::vector<VectorXd> out(N);
    for (std::size_t i = 0; i < N; ++i) out[i] = v.segment(static_cast<Index>(i) * r, r);
    return out;
  };
  auto violation = [&](const VectorXd& cand, const VectorXd& F) {
    double worst = -kInf;
    for (std::size_t j = 0; j < N; ++j)
      if (!preds[j].empty())
        worst = std::max(worst, (F.segment(static_cast<Index>(j) * r, r) - cand.segment(static_cast<Index>(j) * r, r)).maxCoeff());
    return worst;
  };
  if (!(hmin > 0.0)) {
    res.message = "disturbance support h_W(t_j) = " + std::to_string(hmin) +
                  " <= 0 for some template row: W must contain 0 in its interior for the inflation";
    return res;
  }
  VectorXd F, c_prev, d_prev;
  // Extrapolated outer bound, as in templateRpi: c∞ ≈ c_k + Δ_k ρ/(1 − ρ) per entry, inflated,
  // accepted when F(c) ≤ c, then tightened by downward steps that stay F(c) ≤ c.
  auto tryExtrapolated = [&](int k) -> bool {
    if (c_prev.size() != c.size() || d_prev.size() != c.size()) return false;
    const VectorXd d = c - c_prev;
    VectorXd lim = c;
    for (Index q = 0; q < c.size(); ++q) {
      const double rho = std::clamp(d_prev[q] > 1e-300 ? d[q] / d_prev[q] : 0.0, 0.0, 0.995);
      lim[q] = c[q] + d[q] * rho / (1.0 - rho);
    }
    for (double f : {1.02, 1.05, 1.1, 1.2, 1.4, 1.7}) {
      VectorXd cand = f * lim;
      if (!map(cand, F)) return false;
      if (violation(cand, F) > 0.0) continue;
      VectorXd best = cand;
      const int down = downwardSteps(best, F, [&](const VectorXd& next, VectorXd& Fn) {
        return map(next, Fn) && violation(next, Fn) <= 0.0;
      });
      res.method = extrapolationMethod(f, k, down);
      res.iterations = k;
      res.tau = 0.0;
      res.mu = f - 1.0;
      res.offsets = split(best);
      res.worst_violation = rpiViolationPerNode(T, res.offsets, closed_loops, w_support, successors, lp);
      res.certified = res.worst_violation <= 0.0;
      if (res.certified) return true;
    }
    return false;
  };
  bool stopped = false;
  const VectorXd c_floor = c;  // c⁰ > 0
  std::vector<MatrixXd> duals;
  for (int k = 0; k < max_iterations; ++k) {
    if (k > 0 && (k == 15 || k == 30 || k % 60 == 0) && tryExtrapolated(k)) return res;
    if ((k == kPolicyFirst || k == kPolicySwitch) && !glpks.empty() && duals.size() == N) {
      VectorXd cp;
      int used = 0;
      if (policyIterationPerNode(map, preds, duals, 50, c, c_floor, cp, used)) {
        res.method = policyMethod("per-node policy iteration", used, k);
        res.iterations = k + used + 1;
        res.tau = 0.0;
        res.mu = 1e-6;
        res.offsets = split((1.0 + res.mu) * cp);
        res.worst_violation = rpiViolationPerNode(T, res.offsets, closed_loops, w_support, successors, lp);
        res.certified = res.worst_violation <= 0.0;
        if (res.certified) return res;
      }
    }
    const bool want_duals = !glpks.empty() && (k + 1 == kPolicyFirst || k + 1 == kPolicySwitch);  // as templateRpi
    if (!map(c, F, want_duals ? &duals : nullptr)) {
      res.message = "LP failed or unbounded in the per-node RPI iteration " + std::to_string(k);
      res.iterations = k;
      return res;
    }
    res.iterations = k + 1;
    res.tau = std::max(0.0, violation(c, F));
    core::reportProgress("tube sets: per-node RPI iteration " + std::to_string(k + 1) + "/" + std::to_string(max_iterations) +
                         ", tau = " + core::shortNumber(res.tau) + " (min h_W " + core::shortNumber(hmin) + ")");
    core::checkBudget("tube sets: per-node RPI iteration");  // as templateRpi
    if (settled(res.tau, hmin, mu_target)) {
      stopped = true;
      break;
    }
    advance(c, F, c_prev, d_prev);
  }
  if (!stopped && tryExtrapolated(max_iterations)) return res;
  if (!stopped && res.tau >= hmin) {
    res.message = "per-node RPI iteration did not settle in " + std::to_string(max_iterations) +
                  " iterations (tau = " + std::to_string(res.tau) + " >= min h_W = " + std::to_string(hmin) + ")";
    return res;
  }
  // The inflation rule of the common tube, per edge: F(c) ≤ c + τ and c ≥ h_min give
  // F((1 + μ) c) = max_i [(1 + μ)(G_i + w_i) − μ w_i] ≤ (1 + μ) c for μ ≥ τ / (h_min − τ).
  res.method = "per-node fixed-point iteration with certified inflation";
  res.mu = res.tau > 0.0 ? 1.02 * res.tau / (hmin - res.tau) + 1e-12 : 0.0;
  res.offsets = split((1.0 + res.mu) * c);
  res.worst_violation = rpiViolationPerNode(T, res.offsets, closed_loops, w_support, successors, lp);
  res.certified = res.worst_violation <= 0.0;
  if (!res.certified)
    res.message = "LP check of F(c*) <= c* on the edges failed by " + std::to_string(res.worst_violation);
  else if (!stopped)
    res.message = "iteration budget reached; inflation mu = " + std::to_string(res.mu);
  return res;
}

double RakovicResult::support(const VectorXd& d, core::LpSolver& lp) const {
  double sum = 0.0;
  VectorXd dk = d;
  for (int k = 0; k < s; ++k) {
    const core::LpResult res = W.support(dk, lp);
    if (!res.optimal()) return kInf;
    sum += res.value;
    dk = Phi.transpose() * dk;
  }
  return sum / (1.0 - alpha);
}

RakovicResult rakovicRpi(const MatrixXd& Phi, const core::HPolytope& W, double epsilon, core::LpSolver& lp,
                         int max_s) {
  RakovicResult r;
  r.Phi = Phi;
  r.W = W;
  const Index n = Phi.rows();
  auto hW = [&](const VectorXd& d) {
    const core::LpResult res = W.support(d, lp);
    return res.optimal() ? res.value : kInf;
  };
  // Running sums Σ_{k<s} h_W(±(Φ^k)ᵀ e_j).
  VectorXd sum_pos = VectorXd::Zero(n), sum_neg = VectorXd::Zero(n);
  MatrixXd Pk = MatrixXd::Identity(n, n);  // Φ^k
  for (int s = 1; s <= max_s; ++s) {
    for (Index j = 0; j < n; ++j) {
      const VectorXd d = Pk.transpose().col(j);
      sum_pos[j] += hW(d);
      sum_neg[j] += hW(-d);
    }
    Pk = Phi * Pk;  // Φ^s
    double alpha = 0.0;
    for (Index i = 0; i < W.rows(); ++i) {
      if (!(W.h[i] > 0.0)) return r;  // 0 not in the interior of W
      alpha = std::max(alpha, hW(Pk.transpose() * W.H.row(i).transpose()) / W.h[i]);
    }
    const double M = std::max(sum_pos.maxCoeff(), sum_neg.maxCoeff());
    if (alpha <= epsilon / (epsilon + M)) {
      r.s = s;
      r.alpha = alpha;
      r.converged = true;
      return r;
    }
  }
  return r;
}

EllipsoidTube ellipsoidalTube(const std::vector<TubeNodeInput>& nodes, const std::vector<core::Box>& w_boxes) {
  EllipsoidTube out;
  TUBEWALK_DEMAND(nodes.size() == w_boxes.size(), "ellipsoidalTube: sizes");
  if (nodes.empty()) return out;
  const Index n = nodes.front().P.rows();
  if (n == 0 || n > 16) return out;
  std::vector<MatrixXd> sqrtP(nodes.size()), isqrtP(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (nodes[i].P + nodes[i].P.transpose()));
    if (es.eigenvalues().minCoeff() <= 0.0) return out;
    sqrtP[i] = es.operatorSqrt();
    isqrtP[i] = es.operatorInverseSqrt();
  }
  auto indexOf = [&](int id) -> int {
    for (std::size_t k = 0; k < nodes.size(); ++k)
      if (nodes[k].ldi.id == id) return static_cast<int>(k);
    return -1;
  };
  double sqrt_rho = 0.0;
  double worst_lambda = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto loops = closedLoops(nodes[i].ldi, nodes[i].K);
    for (int jid : nodes[i].successors) {
      const int j = indexOf(jid);
      if (j < 0) continue;
      double wmax = 0.0;  // max over the corners of W_i of ‖w‖_{P_j}
      const core::Box& W = w_boxes[i];
      for (unsigned long long k = 0; k < (1ULL << n); ++k) {
        const VectorXd w = W.vertex(k);
        wmax = std::max(wmax, std::sqrt(std::max(0.0, w.dot(nodes[static_cast<std::size_t>(j)].P * w))));
      }
      for (const MatrixXd& Phi : loops) {
        const MatrixXd M = sqrtP[static_cast<std::size_t>(j)] * Phi * isqrtP[i];
        Eigen::JacobiSVD<MatrixXd> svd(M);
        const double lambda = svd.singularValues()(0);
        worst_lambda = std::max(worst_lambda, lambda);
        if (lambda >= 1.0) {
          out.contraction = lambda;
          return out;
        }
        sqrt_rho = std::max(sqrt_rho, wmax / (1.0 - lambda));
      }
    }
  }
  out.valid = true;
  out.contraction = worst_lambda;
  out.rho = sqrt_rho * sqrt_rho;
  return out;
}

}  // namespace tubewalk::design
