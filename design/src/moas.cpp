// Maximal admissible invariant sets of (graph) linear difference inclusions by pruned row
// growing with LP redundancy tests (SPEC §5), redundancy removal and support functions.
// The growth keeps each node's set in one warm-started GLPK problem (GrowingPolytope, set_lp.hpp)
// and adds a round's candidate rows deepest cut first, each re-tested against the rows already
// added (decision 48); the final sets are pruned and checked with the caller's LP solver from
// scratch.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>

#include "parallel.hpp"
#include "set_lp.hpp"
#include "tubewalk/design/redundancy.hpp"
#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

namespace tubewalk::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Relaxation of a row's own bound while probing whether the other rows imply it (keeps the
/// probe bounded; any positive value works).
constexpr double kProbeRelax = 1.0;

/// Right-hand-side scale of a node's LP: max |g| over its constraints (GLPK's tolerances are
/// absolute, decision 34).
double rhsScaleOf(const VectorXd& h) {
  double m = 0.0;
  for (Index i = 0; i < h.size(); ++i)
    if (std::isfinite(h[i])) m = std::max(m, std::abs(h[i]));
  return m > 0.0 ? m : 1.0;
}

/// Drops every active row that the other active rows imply (up to tol), in insertion order.
/// kEmpty when the set is empty (nothing dropped then). With a cap ≥ 0 and `sure` (per row handle:
/// rows no prune can drop, certifiedRows), stops with kOverCap as soon as the rows kept so far
/// and the sure rows not yet probed exceed the cap: the pruned set would exceed it (decision 153).
/// The probes before that are the same as without the cap.
enum class Prune { kDone, kEmpty, kOverCap };
Prune pruneInPlace(GrowingPolytope& P, double tol, Index cap = -1, const std::vector<char>* sure = nullptr) {
  const std::vector<int> rows = P.activeRows();
  auto isSure = [&](int k) { return sure != nullptr && static_cast<std::size_t>(k) < sure->size() && (*sure)[static_cast<std::size_t>(k)] != 0; };
  Index kept = 0, sure_left = 0;
  for (int k : rows) sure_left += isSure(k) ? 1 : 0;
  for (int k : rows) {
    if (cap >= 0 && kept + sure_left > cap) return Prune::kOverCap;
    if (isSure(k)) --sure_left;
    const double v = P.maximizeRelaxed(k, kProbeRelax);
    if (v == -kInf) return Prune::kEmpty;
    if (std::isfinite(v) && v <= P.bound(k) + tol) P.drop(k);
    else ++kept;
  }
  return Prune::kDone;
}

/// certainlyIrredundantRows for the active rows of a growing set, with every row's normal and the
/// witnesses (points the growth's LPs found violating a row when it was added) as directions.
/// Flags by row handle.
std::vector<char> certifiedRows(const GrowingPolytope& P, const std::vector<VectorXd>& witness, double tol) {
  std::vector<char> sure(static_cast<std::size_t>(P.handles()), 0);
  const std::vector<int> act = P.activeRows();
  if (act.empty()) return sure;
  const core::HPolytope S = P.polytope();
  std::vector<VectorXd> dirs;
  for (int h : act)
    if (static_cast<std::size_t>(h) < witness.size() && witness[static_cast<std::size_t>(h)].size() == S.dim())
      dirs.push_back(witness[static_cast<std::size_t>(h)]);
  const std::vector<char> flags = certainlyIrredundantRows(S, dirs, tol);
  for (std::size_t r = 0; r < act.size(); ++r) sure[static_cast<std::size_t>(act[r])] = flags[r];
  return sure;
}

/// Normalised rows with exact duplicates merged (the tighter bound kept); false if a zero row
/// has a negative bound (empty set).
bool normalisedRows(const core::HPolytope& S, std::vector<VectorXd>& f, std::vector<double>& g) {
  for (Index i = 0; i < S.rows(); ++i) {
    const double nrm = S.H.row(i).norm();
    if (!(nrm > 0.0)) {
      if (S.h[i] < 0.0) return false;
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
  return true;
}

}  // namespace

std::vector<char> certainlyIrredundantRows(const core::HPolytope& S, const std::vector<VectorXd>& directions, double tol) {
  const Index m = S.rows(), n = S.dim();
  std::vector<char> hit(static_cast<std::size_t>(m), 0);
  if (m == 0) return hit;
  for (Index r = 0; r < m; ++r)
    if (!(S.h[r] > 0.0) || !std::isfinite(S.h[r])) return hit;  // 0 must be strictly inside
  auto ray = [&](const VectorXd& d) {
    if (d.size() != n || !d.allFinite() || !(d.norm() > 0.0)) return;
    const VectorXd fd = S.H * d;
    Index first = -1;
    double t1 = kInf, t2 = kInf;
    for (Index j = 0; j < m; ++j) {
      if (!(fd[j] > 0.0)) continue;
      const double t = S.h[j] / fd[j];
      if (t < t1) {
        t2 = t1;
        t1 = t;
        first = j;
      } else if (t < t2) {
        t2 = t;
      }
    }
    // The point (1 + kGap/2)·t1·d violates row `first` by (kGap/2)·h_first and keeps every other
    // row j by at least about (kGap/2)·h_j (t2 ≥ (1 + kGap)·t1); kGap ≫ the rounding of the ratios.
    constexpr double kGap = 1e-6;
    if (first >= 0 && t2 >= (1.0 + kGap) * t1 && 0.5 * kGap * S.h[first] > tol) hit[static_cast<std::size_t>(first)] = 1;
  };
  for (Index r = 0; r < m; ++r) ray(S.H.row(r).transpose());
  for (const VectorXd& d : directions) ray(d);
  return hit;
}

VectorXd supportRows(const core::HPolytope& S, const MatrixXd& D, core::LpSolver& lp) {
  return maximizeRows(lp, D, S.H, S.h);
}

core::HPolytope removeRedundantRows(const core::HPolytope& S, core::LpSolver& lp, double tol) {
  const Index r = S.rows();
  const Index n = S.dim();
  if (r == 0) return S;
  std::vector<VectorXd> f;
  std::vector<double> g;
  if (!normalisedRows(S, f, g)) return S;  // 0 ≤ negative: empty set, leave as is
  if (f.empty()) return core::HPolytope(MatrixXd(0, n), VectorXd(0));
  // Row k is redundant if max f_kᵀx over the other kept rows (plus f_kᵀx ≤ g_k + 1 to keep the
  // LP bounded) stays ≤ g_k + tol. With GLPK one warm-started problem answers every probe.
  std::vector<bool> keep(f.size(), true);
  if (dynamic_cast<GlpkLpSolver*>(&lp) != nullptr) {
    const double scale = rhsScaleOf(Eigen::Map<const VectorXd>(g.data(), static_cast<Index>(g.size())));
    // First, every row probed against all the others, in parallel blocks (decision 170). The
    // sequential pass below probes row k against the rows not dropped before it; when no probe
    // here comes within a margin of its bound, that pass would drop nothing (its probes would be
    // these same LPs, to GLPK's accuracy, far inside the margin) and its result is every row.
    {
      constexpr std::size_t kBlock = 32;
      const long blocks = static_cast<long>((f.size() + kBlock - 1) / kBlock);
      std::atomic<bool> unclear{false};  // a probe near its bound: the sequential pass decides (the rest stop)
      detail::parallelFor(blocks, [&](long b) {
        if (unclear.load(std::memory_order_relaxed)) return;
        const GlpkThreadScope scope;
        GrowingPolytope Pb(n, scale);
        for (std::size_t q = 0; q < f.size(); ++q) Pb.addRow(f[q], g[q]);
        const std::size_t k1 = std::min(f.size(), static_cast<std::size_t>(b + 1) * kBlock);
        for (std::size_t k = static_cast<std::size_t>(b) * kBlock; k < k1 && !unclear.load(std::memory_order_relaxed); ++k) {
          const double v = Pb.maximizeRelaxed(static_cast<int>(k), kProbeRelax);
          if (!(std::isfinite(v) && v > g[k] + tol + 1e-7 * (1.0 + std::abs(g[k])))) unclear.store(true, std::memory_order_relaxed);
        }
      });
      if (!unclear.load()) return keptRows(n, f, g, keep);
    }
    GrowingPolytope P(n, scale);
    for (std::size_t q = 0; q < f.size(); ++q) P.addRow(f[q], g[q]);
    for (std::size_t k = 0; k < f.size(); ++k) {
      const double v = P.maximizeRelaxed(static_cast<int>(k), kProbeRelax);
      if (v == -kInf) return S;  // empty: nothing sensible to prune
      if (std::isfinite(v) && v <= g[k] + tol) {
        P.drop(static_cast<int>(k));
        keep[k] = false;
      }
    }
  } else {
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
        h[at] = q == k ? g[q] + kProbeRelax : g[q];
        ++at;
      }
      const core::LpResult res = lp.maximize(f[k], H, h);
      if (res.status == core::LpStatus::kInfeasible) return S;
      if (res.optimal() && res.value <= g[k] + tol) keep[k] = false;
    }
  }
  // Safety net against LP inaccuracy: every removed row must be implied by the kept ones, checked
  // on a freshly loaded problem.
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<std::size_t> removed;
    for (std::size_t q = 0; q < f.size(); ++q)
      if (!keep[q]) removed.push_back(q);
    if (removed.empty()) break;
    const core::HPolytope K = keptRows(n, f, g, keep);
    MatrixXd C(static_cast<Index>(removed.size()), n);
    for (std::size_t k = 0; k < removed.size(); ++k) C.row(static_cast<Index>(k)) = f[removed[k]].transpose();
    const VectorXd v = maximizeRows(lp, C, K.H, K.h);
    bool readded = false;
    for (std::size_t k = 0; k < removed.size(); ++k)
      if (!(v[static_cast<Index>(k)] <= g[removed[k]] + tol)) {
        keep[removed[k]] = true;
        readded = true;
      }
    if (!readded) break;
  }
  return keptRows(n, f, g, keep);
}

MoasResult graphMoas(const std::vector<core::HPolytope>& constraints,
                     const std::vector<std::vector<MatrixXd>>& closed_loops,
                     const std::vector<std::vector<int>>& successors, const MoasOptions& opt, core::LpSolver& lp) {
  const std::size_t N = constraints.size();
  TUBEWALK_DEMAND(closed_loops.size() == N && successors.size() == N, "graphMoas: list sizes");
  for (std::size_t i = 0; i < N; ++i)
    for (int j : successors[i])
      TUBEWALK_DEMAND(j >= 0 && static_cast<std::size_t>(j) < N, "graphMoas: successor index");
  MoasResult out;
  out.sets.resize(N);
  if (N == 0) {
    out.converged = out.invariant = true;
    return out;
  }
  const Index n = constraints.front().dim();
  std::vector<GrowingPolytope> X;
  // Not converged: the sets as far as they grew (not invariant; empty where emptiness was found).
  long long lps = 0;  // work of the growth: LPs against the growing sets (candidates and re-tests)
  auto count = [&]() {
    out.lps = lps;
    out.warm_lps = 0;
    for (const auto& x : X) out.warm_lps += x.warmSolves();
  };
  auto fail = [&](const std::string& msg) {
    count();
    out.converged = false;
    out.message = msg;
    for (std::size_t i = 0; i < N; ++i)
      out.sets[i] = i < X.size() ? X[i].polytope()
                                 : core::HPolytope(MatrixXd::Zero(1, n), VectorXd::Constant(1, -1.0));  // 0 ≤ −1: empty
    return out;
  };
  // X(i) starts as the pruned constraint set; every row of it is "fresh": its preimages under the
  // loops of node i's predecessors are still to be proposed.
  std::vector<std::vector<int>> fresh(N);
  std::vector<Index> rows_at_prune(N, 0);
  X.reserve(N);
  for (std::size_t i = 0; i < N; ++i) {
    const core::HPolytope Ci = removeRedundantRows(constraints[i], lp, opt.redundancy_tol);
    X.emplace_back(n, rhsScaleOf(constraints[i].h));
    for (Index r = 0; r < Ci.rows(); ++r) {
      const double nrm = Ci.H.row(r).norm();
      if (!(nrm > 0.0)) {
        if (Ci.h[r] < 0.0) {
          X.pop_back();  // reported as the empty set
          return fail("terminal set of node index " + std::to_string(i) + " is empty");
        }
        continue;
      }
      fresh[i].push_back(X[i].addRow(Ci.H.row(r).transpose() / nrm, Ci.h[r] / nrm));
    }
    rows_at_prune[i] = X[i].rows();
  }
  out.converged = true;
  // One more LP of the growth at node index i: false when the budget is spent; progress every 20 000.
  auto countLp = [&](std::size_t i) {
    if (++lps > opt.max_lps) return false;
    if (lps % 20000 == 0)
      core::reportProgress("tube sets: terminal-set round " + std::to_string(out.rounds) + ", node index " +
                           std::to_string(i) + ": " + std::to_string(lps) + " LPs, " + std::to_string(X[i].rows()) +
                           " rows");
    return true;
  };
  auto lpBudget = [&]() {
    return "LP budget of " + std::to_string(opt.max_lps) + " reached in round " + std::to_string(out.rounds);
  };
  struct Candidate {
    VectorXd f;
    double g;
    double depth;  // max over X(i) of fᵀx − g: how deep the row cuts (normalised f)
    VectorXd x;    // the maximiser: a point of X(i) that violates the row (its witness)
  };
  // Per node, by row handle: the witness of a row the growth added (empty for the constraint rows).
  std::vector<std::vector<VectorXd>> witness(N);
  auto setWitness = [&](std::size_t i, int h, const VectorXd& x) {
    if (witness[i].size() <= static_cast<std::size_t>(h)) witness[i].resize(static_cast<std::size_t>(h) + 1);
    witness[i][static_cast<std::size_t>(h)] = x;
  };
  // Rounds (breadth first, so round t holds the rows of words of length t): each node i takes the
  // rows added to its successors in the previous round, maps them by every loop of node i, and
  // adds the ones that cut X(i), deepest first, each re-tested against the rows added before it.
  // A fresh row that a later prune removes is implied by rows that are themselves propagated, so
  // its preimages are implied too and it is not propagated.
  for (;;) {
    bool any = false;
    for (const auto& fr : fresh) any = any || !fr.empty();
    if (!any) break;
    if (++out.rounds > opt.max_rounds) return fail("round limit " + std::to_string(opt.max_rounds) + " reached");
    {  // progress (core/budget.hpp): MOAS round and rows so far
      Index rows = 0;
      for (const auto& x : X) rows += x.rows();
      core::reportProgress("tube sets: terminal-set round " + std::to_string(out.rounds) + ", " + std::to_string(rows) +
                           " rows over " + std::to_string(N) + " nodes");
    }
    std::vector<std::vector<std::pair<VectorXd, double>>> src(N);
    for (std::size_t j = 0; j < N; ++j)
      for (int h : fresh[j])
        if (X[j].active(h)) src[j].emplace_back(X[j].normal(h), X[j].bound(h));
    std::vector<std::vector<int>> next(N);
    for (std::size_t i = 0; i < N; ++i) {
      std::vector<Candidate> cand;
      for (int j : successors[i])
        for (const auto& [f0, g0] : src[static_cast<std::size_t>(j)])
          for (const MatrixXd& Phi : closed_loops[i]) {
            VectorXd f = Phi.transpose() * f0;
            const double nrm = f.norm();
            if (!(nrm > 1e-13)) {
              if (g0 < 0.0) return fail("terminal set of node index " + std::to_string(i) + " is empty");
              continue;
            }
            f /= nrm;
            const double g = g0 / nrm;
            if (!countLp(i)) return fail(lpBudget());
            VectorXd xw;
            const double v = X[i].maximize(f, &xw);
            if (v == -kInf) return fail("terminal set of node index " + std::to_string(i) + " became empty");
            const double depth = std::isnan(v) ? kInf : v - g;
            if (depth > opt.redundancy_tol) cand.push_back({std::move(f), g, depth, std::isnan(v) ? VectorXd() : xw});
          }
      if (cand.empty()) continue;
      std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) { return a.depth > b.depth; });
      bool added_any = false;
      for (const Candidate& c : cand) {
        double v = kInf;
        VectorXd xw;
        if (added_any) {
          if (!countLp(i)) return fail(lpBudget());
          v = X[i].maximize(c.f, &xw);
          if (v == -kInf) return fail("terminal set of node index " + std::to_string(i) + " became empty");
        }
        if (!added_any || std::isnan(v) || v > c.g + opt.redundancy_tol) {
          const int h = X[i].addRow(c.f, c.g);
          next[i].push_back(h);
          setWitness(i, h, !added_any ? c.x : std::isnan(v) ? VectorXd() : xw);
          added_any = true;
          // The cap is checked while a round adds rows, not only after it: a round of a fast-growing
          // family can add thousands of rows (each an LP against all rows before it).
          if (X[i].rows() > 2 * opt.row_cap) {
            const std::vector<char> sure = certifiedRows(X[i], witness[i], opt.redundancy_tol);
            const Prune pr = pruneInPlace(X[i], opt.redundancy_tol, opt.row_cap, &sure);
            if (pr == Prune::kEmpty) return fail("terminal set of node index " + std::to_string(i) + " became empty");
            if (pr == Prune::kOverCap || X[i].rows() > opt.row_cap)
              return fail("row cap " + std::to_string(opt.row_cap) + " reached at node index " + std::to_string(i) +
                          " (round " + std::to_string(out.rounds) + ")");
          }
        }
      }
      // Prune when the set has grown by half since the last prune (rows cut by the new ones go).
      if (X[i].rows() > opt.row_cap || 2 * X[i].rows() > 3 * rows_at_prune[i]) {
        const bool over = X[i].rows() > opt.row_cap;  // then the cap decides: stop the prune once it is certain
        const std::vector<char> sure = over ? certifiedRows(X[i], witness[i], opt.redundancy_tol) : std::vector<char>();
        const Prune pr = pruneInPlace(X[i], opt.redundancy_tol, over ? opt.row_cap : -1, &sure);
        if (pr == Prune::kEmpty) return fail("terminal set of node index " + std::to_string(i) + " became empty");
        if (pr == Prune::kOverCap)
          return fail("row cap " + std::to_string(opt.row_cap) + " reached at node index " + std::to_string(i));
        std::vector<int> remap;
        X[i] = X[i].compacted(&remap);
        std::vector<int> kept;
        for (int h : next[i])
          if (remap[static_cast<std::size_t>(h)] >= 0) kept.push_back(remap[static_cast<std::size_t>(h)]);
        next[i] = std::move(kept);
        std::vector<VectorXd> moved(static_cast<std::size_t>(X[i].handles()));
        for (std::size_t h = 0; h < remap.size() && h < witness[i].size(); ++h)
          if (remap[h] >= 0) moved[static_cast<std::size_t>(remap[h])] = std::move(witness[i][h]);
        witness[i] = std::move(moved);
        rows_at_prune[i] = X[i].rows();
      }
      if (X[i].rows() > opt.row_cap)
        return fail("row cap " + std::to_string(opt.row_cap) + " reached at node index " + std::to_string(i));
    }
    fresh = std::move(next);
  }
  count();
  for (std::size_t i = 0; i < N; ++i) out.sets[i] = removeRedundantRows(X[i].polytope(), lp, opt.redundancy_tol);
  out.worst_violation = graphInvarianceViolation(out.sets, closed_loops, successors, lp);
  out.invariant = out.worst_violation <= 1e-8;
  if (!out.invariant && out.message.empty())
    out.message = "invariance check failed by " + std::to_string(out.worst_violation);
  return out;
}

double graphInvarianceViolation(const std::vector<core::HPolytope>& sets,
                                const std::vector<std::vector<MatrixXd>>& closed_loops,
                                const std::vector<std::vector<int>>& successors, core::LpSolver& lp) {
  const std::size_t N = sets.size();
  TUBEWALK_DEMAND(closed_loops.size() == N && successors.size() == N, "graphInvarianceViolation: list sizes");
  double worst = -kInf;
  for (std::size_t i = 0; i < N; ++i) {
    std::vector<VectorXd> cf;
    std::vector<double> cg;
    std::vector<std::size_t> seen;  // successors' sets taken so far: an equal set adds the same rows (decision 152)
    for (int j : successors[i]) {
      TUBEWALK_DEMAND(j >= 0 && static_cast<std::size_t>(j) < N, "graphInvarianceViolation: successor index");
      const core::HPolytope& Xj = sets[static_cast<std::size_t>(j)];
      bool same = false;
      for (std::size_t k : seen) same = same || (sets[k].H.rows() == Xj.H.rows() && sets[k].H.cols() == Xj.H.cols() && sets[k].H == Xj.H && sets[k].h == Xj.h);
      if (same) continue;
      seen.push_back(static_cast<std::size_t>(j));
      for (Index r = 0; r < Xj.rows(); ++r)
        for (const MatrixXd& Phi : closed_loops[i]) {
          cf.push_back(Phi.transpose() * Xj.H.row(r).transpose());
          cg.push_back(Xj.h[r]);
        }
    }
    if (cf.empty()) continue;
    MatrixXd C(static_cast<Index>(cf.size()), sets[i].dim());
    for (std::size_t k = 0; k < cf.size(); ++k) C.row(static_cast<Index>(k)) = cf[k].transpose();
    const VectorXd vals = supportRows(sets[i], C, lp);
    for (std::size_t k = 0; k < cf.size(); ++k) {
      const double v = vals[static_cast<Index>(k)];
      worst = std::max(worst, std::isnan(v) ? kInf : v - cg[k]);
    }
  }
  return worst == -kInf ? 0.0 : worst;
}

MoasResult scaledTubeTerminalSets(const core::HPolytope& Z, const std::vector<core::HPolytope>& constraints,
                                  const std::vector<std::vector<MatrixXd>>& closed_loops,
                                  const std::vector<std::vector<int>>& successors, core::LpSolver& lp,
                                  std::vector<double>* scales, bool lp_check) {
  return scaledTubeTerminalSets(std::vector<core::HPolytope>(constraints.size(), Z), constraints, closed_loops, successors,
                                lp, scales, lp_check);
}

MoasResult scaledTubeTerminalSets(const std::vector<core::HPolytope>& tubes, const std::vector<core::HPolytope>& constraints,
                                  const std::vector<std::vector<MatrixXd>>& closed_loops,
                                  const std::vector<std::vector<int>>& successors, core::LpSolver& lp,
                                  std::vector<double>* scales, bool lp_check) {
  const std::size_t N = constraints.size();
  TUBEWALK_DEMAND(closed_loops.size() == N && successors.size() == N && tubes.size() == N,
                  "scaledTubeTerminalSets: list sizes");
  MoasResult out;
  out.sets.resize(N);
  // Largest scale that fits each node's constraints: α Z ⊆ C(i) iff α h_Z(G_r) ≤ g_r for every row.
  std::vector<double> fit(N, kInf);
  for (std::size_t i = 0; i < N; ++i) {
    const VectorXd hz = supportRows(tubes[i], constraints[i].H, lp);
    for (Index r = 0; r < hz.size(); ++r) {
      const double g = constraints[i].h[r];
      if (std::isnan(hz[r]) || hz[r] == kInf) fit[i] = std::min(fit[i], g >= 0.0 ? 0.0 : -kInf);
      else if (hz[r] > 0.0) fit[i] = std::min(fit[i], g / hz[r]);
      else if (g < 0.0) fit[i] = -kInf;  // h_Z ≤ 0 < −g: no scale fits
    }
  }
  // α_i = min over the nodes reachable from i (graph search from every node; graphs are small).
  std::vector<double> alpha(N, kInf);
  for (std::size_t i = 0; i < N; ++i) {
    std::vector<bool> seen(N, false);
    std::vector<std::size_t> stack = {i};
    seen[i] = true;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      alpha[i] = std::min(alpha[i], fit[k]);
      for (int j : successors[k]) {
        TUBEWALK_DEMAND(j >= 0 && static_cast<std::size_t>(j) < N, "scaledTubeTerminalSets: successor index");
        if (!seen[static_cast<std::size_t>(j)]) {
          seen[static_cast<std::size_t>(j)] = true;
          stack.push_back(static_cast<std::size_t>(j));
        }
      }
    }
    alpha[i] *= 1.0 - 1e-5;  // leaves the proved admissibility check a relative slack (decision 51)
  }
  if (scales != nullptr) *scales = alpha;
  for (std::size_t i = 0; i < N; ++i) {
    if (!(alpha[i] > 0.0) || !std::isfinite(alpha[i])) {
      out.converged = false;
      out.message = "scaled tube terminal set: no positive scale of Z_x fits the constraints of node index " +
                    std::to_string(i);
      for (std::size_t k = 0; k < N; ++k) out.sets[k] = core::HPolytope(tubes[k].H, std::max(0.0, alpha[k]) * tubes[k].h);
      return out;
    }
    out.sets[i] = core::HPolytope(tubes[i].H, alpha[i] * tubes[i].h);
  }
  out.converged = true;
  if (!lp_check) {  // the caller proves the family (decision 161)
    out.worst_violation = std::numeric_limits<double>::quiet_NaN();
    out.invariant = false;
    return out;
  }
  out.worst_violation = graphInvarianceViolation(out.sets, closed_loops, successors, lp);
  out.invariant = out.worst_violation <= 1e-8;
  if (!out.invariant) out.message = "invariance check failed by " + std::to_string(out.worst_violation);
  return out;
}

}  // namespace tubewalk::design
