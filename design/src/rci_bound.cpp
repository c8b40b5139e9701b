// The gain-independent robust-control-invariance bound (rci_bound.hpp, decision 148).
#include "tubewalk/design/rci_bound.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "parallel.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/interval.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"
#include "tubewalk/design/verify.hpp"

namespace tubewalk::design {

using core::Interval;

std::string toString(RciBoundStatus s) {
  switch (s) {
    case RciBoundStatus::kEmpty: return "empty";
    case RciBoundStatus::kConverged: return "converged";
    case RciBoundStatus::kIterationLimit: return "iteration limit";
    case RciBoundStatus::kTimeLimit: return "time limit";
    case RciBoundStatus::kNotRun: return "not run";
  }
  return "?";
}

namespace {

std::string num(double v, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

std::string stateName(const std::vector<std::string>& names, Index j) {
  return j < static_cast<Index>(names.size()) ? names[static_cast<std::size_t>(j)] : "state " + std::to_string(j);
}

/// The multipliers of one LP row of maximizeBatch as VerifiedPolytope::dualBound takes them:
/// (row, value) for the entries > 0 and finite (any other entry counts as 0: still y ≥ 0).
std::vector<std::pair<int, double>> positiveMultipliers(const VectorXd& lambda) {
  std::vector<std::pair<int, double>> y;
  for (Index q = 0; q < lambda.size(); ++q)
    if (lambda[q] > 0.0 && std::isfinite(lambda[q])) y.emplace_back(static_cast<int>(q), lambda[q]);
  return y;
}

struct NodeStep {
  core::Box next;       ///< the new box (may be empty)
  bool empty = false;
  std::string reason;
  int state = -1;  ///< the coordinate that showed it (−1: the whole LP)
  long lps = 0;
};

}  // namespace

std::string RciBoundResult::summary(const std::vector<std::string>& state_names) const {
  std::ostringstream s;
  s << "gain-independent bound (robust control invariance, box outer approximation): ";
  switch (status) {
    case RciBoundStatus::kEmpty:
      s << "EMPTY at node " << empty_node << " after " << iterations << " iterations ("
        << (empty_state >= 0 ? stateName(state_names, empty_state) + ": " : std::string()) << empty_reason
        << "): no gains K_i, no tube (common or per node) and no feedback that does not know the vertex keep the "
           "error in bounds.state_error with the input in bounds.input_error under this W and this polytope; "
           "a proof (weak LP duality in interval arithmetic)";
      break;
    case RciBoundStatus::kConverged:
    case RciBoundStatus::kIterationLimit:
    case RciBoundStatus::kTimeLimit: {
      s << "inconclusive (" << toString(status) << " after " << iterations
        << " iterations): every tube lies inside the boxes below; largest cut into dX " << num(100.0 * shrink, 3)
        << " %";
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        std::ostringstream t;
        const core::Box& b = boxes[k];
        for (Index j = 0; j < b.dim() && j < static_cast<Index>(half_widths.size()); ++j) {
          const double r = 0.5 * (b.upper[j] - b.lower[j]) / half_widths[static_cast<std::size_t>(j)];
          if (r < 0.999) t << " " << stateName(state_names, j) << " [" << num(b.lower[j]) << ", " << num(b.upper[j]) << "]";
        }
        if (!t.str().empty()) s << "; node " << (k < ids.size() ? ids[k] : static_cast<int>(k)) << ":" << t.str();
      }
      break;
    }
    case RciBoundStatus::kNotRun: s << "not run"; break;
  }
  s << " [" << lps << " LPs (" << cached_lps << " from the basis cache), " << num(seconds, 3) << " s]";
  return s.str();
}

RciBoundResult robustControlInvariantBound(const std::vector<RciNodeInput>& nodes, const core::Box& state_error,
                                           const RciBoundOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RciBoundResult out;
  const Index n = state_error.dim();
  const Index m = nodes.empty() ? 0 : nodes.front().input.dim();
  TUBEWALK_DEMAND(n > 0, "robustControlInvariantBound: dimensions");
  for (const RciNodeInput& nd : nodes) {
    TUBEWALK_DEMAND(nd.disturbance.dim() == n && nd.input.dim() == m, "robustControlInvariantBound: W / input dimension");
    for (const JacobianVertex& v : nd.vertices)
      TUBEWALK_DEMAND(v.A.rows() == n && v.A.cols() == n && v.B.rows() == n && v.B.cols() == m,
                      "robustControlInvariantBound: vertex dimensions");
  }
  std::map<int, std::size_t> pos;
  for (std::size_t k = 0; k < nodes.size(); ++k) pos[nodes[k].id] = k;
  const std::size_t N = nodes.size();
  std::vector<core::Box> box(N, state_error);
  const VectorXd half = state_error.upper.cwiseMax(-state_error.lower);

  // Per node the constant parts of the LP: rows [A_v B_v] and −[A_v B_v] for every vertex, then
  // the own box rows (±e on x) and the input box rows (±e on u); only the right-hand sides change.
  const Index nz = n + m;
  std::vector<MatrixXd> G(N);
  for (std::size_t k = 0; k < N; ++k) {
    const Index V = static_cast<Index>(nodes[k].vertices.size());
    MatrixXd& g = G[k];
    g.setZero(2 * n * V + 2 * nz, nz);
    for (Index v = 0; v < V; ++v) {
      const JacobianVertex& jv = nodes[k].vertices[static_cast<std::size_t>(v)];
      g.block(2 * n * v, 0, n, n) = jv.A;
      g.block(2 * n * v, n, n, m) = jv.B;
      g.block(2 * n * v + n, 0, n, n) = -jv.A;
      g.block(2 * n * v + n, n, n, m) = -jv.B;
    }
    g.block(2 * n * V, 0, nz, nz) = MatrixXd::Identity(nz, nz);
    g.block(2 * n * V + nz, 0, nz, nz) = -MatrixXd::Identity(nz, nz);
  }
  MatrixXd C(2 * n, nz);
  C.setZero();
  for (Index j = 0; j < n; ++j) {
    C(2 * j, j) = 1.0;
    C(2 * j + 1, j) = -1.0;
  }
  std::vector<GlpkLpSolver> lps(N);

  auto step = [&](std::size_t k, NodeStep& res) {
    const RciNodeInput& nd = nodes[k];
    const core::Box& input_error = nd.input;
    res.next = box[k];
    if (nd.successors.empty() || nd.vertices.empty()) return;
    // Target box ∩_j B_j ⊖ W_i, rounded outward (a larger target gives a larger set: sound).
    VectorXd tlo = VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
    VectorXd thi = VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    for (int j : nd.successors) {
      const auto it = pos.find(j);
      if (it == pos.end()) continue;
      tlo = tlo.cwiseMax(box[it->second].lower);
      thi = thi.cwiseMin(box[it->second].upper);
    }
    for (Index r = 0; r < n; ++r) {
      tlo[r] = (Interval(tlo[r]) - Interval(nd.disturbance.lower[r])).lo;
      thi[r] = (Interval(thi[r]) - Interval(nd.disturbance.upper[r])).hi;
      if (tlo[r] > thi[r]) {
        res.empty = true;
        res.state = static_cast<int>(r);
        res.reason = "W_i is wider than the successors' boxes";
        return;
      }
    }
    const Index V = static_cast<Index>(nd.vertices.size());
    VectorXd h(G[k].rows());
    for (Index v = 0; v < V; ++v) {
      h.segment(2 * n * v, n) = thi;
      h.segment(2 * n * v + n, n) = -tlo;
    }
    h.segment(2 * n * V, n) = box[k].upper;
    h.segment(2 * n * V + n, m) = input_error.upper;
    h.segment(2 * n * V + nz, n) = -box[k].lower;
    h.segment(2 * n * V + nz + n, m) = -input_error.lower;
    // Every variable is boxed by its own rows, so this box contains the LP's feasible set and
    // VerifiedPolytope::dualBound (weak duality in interval arithmetic) is sound for any y ≥ 0.
    core::Box zbox;
    zbox.lower.resize(nz);
    zbox.upper.resize(nz);
    zbox.lower.head(n) = box[k].lower;
    zbox.lower.tail(m) = input_error.lower;
    zbox.upper.head(n) = box[k].upper;
    zbox.upper.tail(m) = input_error.upper;
    MatrixXd duals;
    const VectorXd vals = lps[k].maximizeBatch(C, G[k], h, &duals);
    res.lps += C.rows();
    const core::HPolytope S(G[k], h);
    bool infeasible = false;
    for (Index q = 0; q < C.rows(); ++q) {
      if (vals[q] == -std::numeric_limits<double>::infinity()) {
        infeasible = true;
        continue;
      }
      if (!std::isfinite(vals[q])) continue;  // unbounded or error: keep the old bound
      const double ub = verified::VerifiedPolytope::dualBound(S, positiveMultipliers(duals.row(q).transpose()),
                                                              verified::toInterval(VectorXd(C.row(q).transpose())), zbox);
      const Index j = q / 2;
      if (q % 2 == 0)
        res.next.upper[j] = std::min(res.next.upper[j], ub);
      else
        res.next.lower[j] = std::max(res.next.lower[j], -ub);
    }
    for (Index j = 0; j < n; ++j)
      if (res.next.lower[j] > res.next.upper[j]) {
        res.empty = true;
        res.state = static_cast<int>(j);
        res.reason = "the proved upper and lower bounds cross";
        return;
      }
    if (infeasible) {
      // Farkas: max −s s.t. G z − s·1 ≤ h; the multipliers λ ≥ 0 of an optimum with −s* < 0
      // have Gᵀλ ≈ 0, λᵀh ≈ −s*; a negative proved bound of max 0ᵀz from them proves the set empty
      // (dualBound takes the smaller of that and the box's own bound 0, so only a proof is < 0).
      MatrixXd Gs(G[k].rows(), nz + 1);
      Gs << G[k], -VectorXd::Ones(G[k].rows());
      VectorXd cs = VectorXd::Zero(nz + 1);
      cs[nz] = -1.0;
      MatrixXd fd;
      GlpkLpSolver phase1;
      const VectorXd v1 = phase1.maximizeBatch(cs.transpose(), Gs, h, &fd);
      res.lps += 1;
      if (std::isfinite(v1[0]) && v1[0] < 0.0) {
        const double ub = verified::VerifiedPolytope::dualBound(S, positiveMultipliers(fd.row(0).transpose()),
                                                                verified::toInterval(VectorXd(VectorXd::Zero(nz))), zbox);
        if (ub < 0.0) {
          res.empty = true;
          res.reason = "LP infeasible, Farkas multiplier bound " + num(ub, 3) + " < 0";
        }
      }
    }
  };

  for (int it = 0; it < options.max_iterations; ++it) {
    try {
      core::checkBudget("the robust-control-invariance bound");
    } catch (const core::BudgetExceeded&) {
      out.status = RciBoundStatus::kTimeLimit;
      break;
    }
    std::vector<NodeStep> steps(N);
    detail::parallelFor(static_cast<long>(N), [&](long k) { step(static_cast<std::size_t>(k), steps[static_cast<std::size_t>(k)]); });
    out.iterations = it + 1;
    double moved = 0.0;
    for (std::size_t k = 0; k < N; ++k) {
      out.lps += steps[k].lps;
      if (steps[k].empty && out.empty_node < 0) {
        out.empty_node = nodes[k].id;
        out.empty_reason = steps[k].reason;
        out.empty_state = steps[k].state;
      }
    }
    if (out.empty_node >= 0) {
      out.status = RciBoundStatus::kEmpty;
      break;
    }
    for (std::size_t k = 0; k < N; ++k) {
      for (Index j = 0; j < n; ++j) {
        const double s = half[j] > 0.0 ? half[j] : 1.0;
        moved = std::max(moved, (box[k].lower[j] - steps[k].next.lower[j]) / -s);
        moved = std::max(moved, (box[k].upper[j] - steps[k].next.upper[j]) / s);
      }
      box[k] = steps[k].next;
    }
    if ((it + 1) % 50 == 0) {
      double cut = 0.0;
      for (std::size_t k = 0; k < N; ++k)
        for (Index j = 0; j < n; ++j)
          if (half[j] > 0.0) cut = std::max(cut, 1.0 - 0.5 * (box[k].upper[j] - box[k].lower[j]) / half[j]);
      core::reportProgress("tube sets: gain-independent bound, iteration " + std::to_string(it + 1) + ", largest cut into dX " +
                           num(100.0 * cut, 3) + " %");
    }
    if (moved <= options.tolerance) {
      out.status = RciBoundStatus::kConverged;
      break;
    }
    out.status = RciBoundStatus::kIterationLimit;
  }
  for (const GlpkLpSolver& lp : lps) out.cached_lps += lp.cachedSolves();
  out.boxes = box;
  for (const RciNodeInput& nd : nodes) out.ids.push_back(nd.id);
  for (Index j = 0; j < n; ++j) out.half_widths.push_back(half[j] > 0.0 ? half[j] : 1.0);
  for (const core::Box& b : box)
    for (Index j = 0; j < n; ++j)
      if (half[j] > 0.0)
        out.shrink = std::max(out.shrink, 1.0 - 0.5 * (b.upper[j] - b.lower[j]) / half[j]);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

RciBoundResult rciBoundOfTubeSets(const TubeSetInput& in, const std::vector<NodeLdi>& ldi, const TubeSetResult& ts,
                                  const RciBoundOptions& options) {
  std::vector<RciNodeInput> nodes;
  const Index n = in.state_error.dim(), m = in.input_limits.dim();
  for (std::size_t k = 0; k < in.nodes.size() && k < ldi.size(); ++k) {
    const TubeNodeInput& tn = in.nodes[k];
    const NodeTubeReport* rep = nullptr;
    for (const NodeTubeReport& r : ts.nodes)
      if (r.id == tn.ldi.id) rep = &r;
    if (rep == nullptr || rep->effective.dim() != n || !rep->effective.lower.allFinite() ||
        !rep->effective.upper.allFinite())
      return {};  // W is not known for every node: not run
    RciNodeInput r;
    r.id = tn.ldi.id;
    r.vertices = ldi[k].vertices;
    r.disturbance = rep->effective;
    r.successors = tn.successors;
    const core::Box& ur = tn.u_ref_range.dim() == m ? tn.u_ref_range
                                                     : core::Box(in.input_limits.center(), in.input_limits.center());
    r.input = core::Box(in.input_limits.lower - ur.lower, in.input_limits.upper - ur.upper);
    if (in.input_error.dim() == m) {
      r.input.lower = r.input.lower.cwiseMax(in.input_error.lower);
      r.input.upper = r.input.upper.cwiseMin(in.input_error.upper);
    }
    nodes.push_back(std::move(r));
  }
  core::reportProgress("tube sets: gain-independent bound (robust control invariance) of " +
                       std::to_string(nodes.size()) + " nodes");
  return robustControlInvariantBound(nodes, in.state_error, options);
}


}  // namespace tubewalk::design
