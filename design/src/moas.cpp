// Maximal admissible invariant sets of (graph) linear difference inclusions by pruned row
// growing with LP redundancy tests (SPEC §5), redundancy removal and support functions.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

namespace tubewalk::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void appendRow(core::HPolytope& S, const VectorXd& f, double g) {
  const Index r = S.rows();
  const Index n = f.size();
  MatrixXd H(r + 1, n);
  VectorXd h(r + 1);
  if (r > 0) {
    H.topRows(r) = S.H;
    h.head(r) = S.h;
  }
  H.row(r) = f.transpose();
  h[r] = g;
  S = core::HPolytope(std::move(H), std::move(h));
}

}  // namespace

VectorXd supportRows(const core::HPolytope& S, const MatrixXd& D, core::LpSolver& lp) {
  return maximizeRows(lp, D, S.H, S.h);
}

core::HPolytope removeRedundantRows(const core::HPolytope& S, core::LpSolver& lp, double tol) {
  const Index r = S.rows();
  const Index n = S.dim();
  if (r == 0) return S;
  // Normalise rows and drop exact duplicates first (keep the tighter bound).
  std::vector<VectorXd> f;
  std::vector<double> g;
  for (Index i = 0; i < r; ++i) {
    const double nrm = S.H.row(i).norm();
    if (!(nrm > 0.0)) {
      if (S.h[i] < 0.0) return S;  // 0 ≤ negative: empty set, leave as is
      continue;
    }
    VectorXd fi = S.H.row(i).transpose() / nrm;
    const double gi = S.h[i] / nrm;
    bool dup = false;
    for (std::size_t k = 0; k < f.size() && !dup; ++k)
      if ((f[k] - fi).lpNorm<Eigen::Infinity>() <= 1e-12) {
        g[k] = std::min(g[k], gi);
        dup = true;
      }
    if (!dup) {
      f.push_back(std::move(fi));
      g.push_back(gi);
    }
  }
  // Row k is redundant if max f_kᵀx over the other kept rows (plus f_kᵀx ≤ g_k + 1 to keep the
  // LP bounded) stays ≤ g_k + tol.
  std::vector<bool> keep(f.size(), true);
  for (std::size_t k = 0; k < f.size(); ++k) {
    Index cnt = 0;
    for (std::size_t q = 0; q < f.size(); ++q)
      if (keep[q]) ++cnt;
    MatrixXd H(cnt, n);
    VectorXd h(cnt);
    Index at = 0;
    for (std::size_t q = 0; q < f.size(); ++q) {
      if (!keep[q]) continue;
      H.row(at) = f[q].transpose();
      h[at] = q == k ? g[q] + 1.0 : g[q];
      ++at;
    }
    const core::LpResult res = lp.maximize(f[k], H, h);
    if (res.status == core::LpStatus::kInfeasible) return S;  // empty: nothing sensible to prune
    if (res.optimal() && res.value <= g[k] + tol) keep[k] = false;
  }
  // Safety net against LP inaccuracy: every removed row must be implied by the kept ones.
  for (int pass = 0; pass < 3; ++pass) {
    Index kept = 0;
    for (bool b : keep) kept += b ? 1 : 0;
    MatrixXd Hk(kept, n);
    VectorXd hk(kept);
    std::vector<std::size_t> removed;
    Index at = 0;
    for (std::size_t q = 0; q < f.size(); ++q) {
      if (keep[q]) {
        Hk.row(at) = f[q].transpose();
        hk[at++] = g[q];
      } else {
        removed.push_back(q);
      }
    }
    if (removed.empty()) break;
    MatrixXd C(static_cast<Index>(removed.size()), n);
    for (std::size_t k = 0; k < removed.size(); ++k) C.row(static_cast<Index>(k)) = f[removed[k]].transpose();
    const VectorXd v = maximizeRows(lp, C, Hk, hk);
    bool readded = false;
    for (std::size_t k = 0; k < removed.size(); ++k)
      if (!(v[static_cast<Index>(k)] <= g[removed[k]] + tol)) {
        keep[removed[k]] = true;
        readded = true;
      }
    if (!readded) break;
  }
  Index cnt = 0;
  for (bool b : keep) cnt += b ? 1 : 0;
  MatrixXd H(cnt, n);
  VectorXd h(cnt);
  Index at = 0;
  for (std::size_t q = 0; q < f.size(); ++q)
    if (keep[q]) {
      H.row(at) = f[q].transpose();
      h[at] = g[q];
      ++at;
    }
  return core::HPolytope(std::move(H), std::move(h));
}

MoasResult graphMoas(const std::vector<core::HPolytope>& constraints,
                     const std::vector<std::vector<MatrixXd>>& closed_loops,
                     const std::vector<std::vector<int>>& successors, const MoasOptions& opt, core::LpSolver& lp) {
  const std::size_t N = constraints.size();
  TUBEWALK_DEMAND(closed_loops.size() == N && successors.size() == N, "graphMoas: list sizes");
  MoasResult out;
  std::vector<std::vector<int>> preds(N);
  for (std::size_t i = 0; i < N; ++i)
    for (int j : successors[i]) {
      TUBEWALK_DEMAND(j >= 0 && static_cast<std::size_t>(j) < N, "graphMoas: successor index");
      preds[static_cast<std::size_t>(j)].push_back(static_cast<int>(i));
    }
  out.sets.resize(N);
  // Rows waiting to be propagated to the predecessors: (node, f, g).
  struct Pending {
    int node;
    VectorXd f;
    double g;
  };
  std::deque<Pending> queue;
  for (std::size_t i = 0; i < N; ++i) {
    out.sets[i] = removeRedundantRows(constraints[i], lp, opt.redundancy_tol);
    for (Index r = 0; r < out.sets[i].rows(); ++r)
      queue.push_back({static_cast<int>(i), out.sets[i].H.row(r).transpose(), out.sets[i].h[r]});
  }
  out.converged = true;
  // Rounds: take every pending row, form the candidates (Φ_{i,v}ᵀ f, g) for every predecessor i,
  // evaluate them against X(i) in one batch, add the non-redundant ones and queue them.
  while (!queue.empty()) {
    if (++out.rounds > opt.max_rounds) {
      out.converged = false;
      out.message = "round limit " + std::to_string(opt.max_rounds) + " reached";
      break;
    }
    std::vector<Pending> batch(queue.begin(), queue.end());
    queue.clear();
    for (std::size_t i = 0; i < N; ++i) {
      std::vector<VectorXd> cf;
      std::vector<double> cg;
      for (const Pending& p : batch) {
        if (std::find(successors[i].begin(), successors[i].end(), p.node) == successors[i].end()) continue;
        for (const MatrixXd& Phi : closed_loops[i]) {
          VectorXd f = Phi.transpose() * p.f;
          double g = p.g;
          const double nrm = f.norm();
          if (!(nrm > 1e-13)) {
            if (g < 0.0) {
              out.converged = false;
              out.message = "terminal set of node index " + std::to_string(i) + " is empty";
              return out;
            }
            continue;
          }
          f /= nrm;
          g /= nrm;
          cf.push_back(std::move(f));
          cg.push_back(g);
        }
      }
      if (cf.empty()) continue;
      MatrixXd C(static_cast<Index>(cf.size()), static_cast<Index>(cf.front().size()));
      for (std::size_t k = 0; k < cf.size(); ++k) C.row(static_cast<Index>(k)) = cf[k].transpose();
      const VectorXd vals = supportRows(out.sets[i], C, lp);
      std::size_t added = 0;
      for (std::size_t k = 0; k < cf.size(); ++k) {
        const double v = vals[static_cast<Index>(k)];
        if (v == -kInf) {
          out.converged = false;
          out.message = "terminal set of node index " + std::to_string(i) + " became empty";
          return out;
        }
        if (std::isnan(v) || v > cg[k] + opt.redundancy_tol) {
          appendRow(out.sets[i], cf[k], cg[k]);
          queue.push_back({static_cast<int>(i), cf[k], cg[k]});
          ++added;
        }
      }
      if (added > 0 && out.sets[i].rows() > opt.row_cap / 2) {
        // Prune before the next round; pending rows that became redundant are still valid.
        out.sets[i] = removeRedundantRows(out.sets[i], lp, opt.redundancy_tol);
      }
      if (out.sets[i].rows() > opt.row_cap) {
        out.converged = false;
        out.message = "row cap " + std::to_string(opt.row_cap) + " reached at node index " + std::to_string(i);
        queue.clear();
        break;
      }
    }
    if (!out.converged) break;
  }
  for (std::size_t i = 0; i < N; ++i) out.sets[i] = removeRedundantRows(out.sets[i], lp, opt.redundancy_tol);
  // Final invariance check: h_{X(i)}(Φ_{i,v}ᵀ f) ≤ g for every row (f, g) of every X(j), j ∈ N⁺(i).
  out.worst_violation = -kInf;
  for (std::size_t i = 0; i < N; ++i) {
    std::vector<VectorXd> cf;
    std::vector<double> cg;
    for (int j : successors[i]) {
      const core::HPolytope& Xj = out.sets[static_cast<std::size_t>(j)];
      for (Index r = 0; r < Xj.rows(); ++r)
        for (const MatrixXd& Phi : closed_loops[i]) {
          cf.push_back(Phi.transpose() * Xj.H.row(r).transpose());
          cg.push_back(Xj.h[r]);
        }
    }
    if (cf.empty()) continue;
    MatrixXd C(static_cast<Index>(cf.size()), static_cast<Index>(cf.front().size()));
    for (std::size_t k = 0; k < cf.size(); ++k) C.row(static_cast<Index>(k)) = cf[k].transpose();
    const VectorXd vals = supportRows(out.sets[i], C, lp);
    for (std::size_t k = 0; k < cf.size(); ++k) {
      const double v = vals[static_cast<Index>(k)];
      const double viol = std::isnan(v) ? kInf : v - cg[k];
      out.worst_violation = std::max(out.worst_violation, viol);
    }
  }
  if (out.worst_violation == -kInf) out.worst_violation = 0.0;
  out.invariant = out.worst_violation <= 1e-8;
  if (!out.invariant && out.message.empty())
    out.message = "invariance check failed by " + std::to_string(out.worst_violation);
  return out;
}

}  // namespace tubewalk::design
