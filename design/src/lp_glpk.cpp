#include "tubewalk/design/lp_glpk.hpp"

#include <glpk.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <vector>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/budget.hpp"
#include "group_max.hpp"
#include "parallel.hpp"
#include "vertex_lp.hpp"

namespace tubewalk::design {
namespace {

struct ProbDeleter {
  void operator()(glp_prob* p) const { glp_delete_prob(p); }
};
using ProbPtr = std::unique_ptr<glp_prob, ProbDeleter>;

/// Loads max cᵀx, A x ≤ b, x free into a new GLPK problem (dense; zeros skipped).
ProbPtr load(const MatrixXd& A, const VectorXd& b) {
  glp_term_out(GLP_OFF);
  ProbPtr p(glp_create_prob());
  glp_set_obj_dir(p.get(), GLP_MAX);
  const int r = static_cast<int>(A.rows());
  const int n = static_cast<int>(A.cols());
  if (r > 0) glp_add_rows(p.get(), r);
  if (n > 0) glp_add_cols(p.get(), n);
  for (int j = 1; j <= n; ++j) glp_set_col_bnds(p.get(), j, GLP_FR, 0.0, 0.0);
  for (int i = 1; i <= r; ++i) glp_set_row_bnds(p.get(), i, GLP_UP, 0.0, b[i - 1]);
  std::vector<int> ia(1, 0), ja(1, 0);
  std::vector<double> ar(1, 0.0);
  ia.reserve(static_cast<std::size_t>(r * n) + 1);
  ja.reserve(ia.capacity());
  ar.reserve(ia.capacity());
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < n; ++j)
      if (A(i, j) != 0.0) {
        ia.push_back(i + 1);
        ja.push_back(j + 1);
        ar.push_back(A(i, j));
      }
  glp_load_matrix(p.get(), static_cast<int>(ar.size()) - 1, ia.data(), ja.data(), ar.data());
  // No glp_scale_prob: with free columns it returned x = 0 as "optimal" on 6×132 template LPs.
  return p;
}

/// Solves the loaded problem for objective c (warm start from the current basis).
core::LpResult solve(glp_prob* p, const VectorXd& c, bool want_x) {
  core::checkBudget("an LP of the tube sets");  // the active time budget (core/budget.hpp) ends long set computations
  const int n = static_cast<int>(c.size());
  for (int j = 1; j <= n; ++j) glp_set_obj_coef(p, j, c[j - 1]);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  int rc = glp_simplex(p, &parm);
  if (rc != 0) {  // bad or singular basis: restart from the standard basis, then dual simplex
    glp_std_basis(p);
    rc = glp_simplex(p, &parm);
    if (rc != 0) {
      glp_adv_basis(p, 0);
      parm.meth = GLP_DUALP;
      rc = glp_simplex(p, &parm);
    }
  }
  core::LpResult res;
  if (rc != 0) {
    glp_std_basis(p);
    res.status = core::LpStatus::kError;
    return res;
  }
  switch (glp_get_status(p)) {
    case GLP_OPT:
      res.status = core::LpStatus::kOptimal;
      res.value = glp_get_obj_val(p);
      if (want_x) {
        res.x.resize(n);
        for (int j = 1; j <= n; ++j) res.x[j - 1] = glp_get_col_prim(p, j);
      }
      break;
    case GLP_UNBND: res.status = core::LpStatus::kUnbounded; break;
    case GLP_NOFEAS: res.status = core::LpStatus::kInfeasible; break;
    default:
      // GLP_INFEAS / GLP_UNDEF after a successful call: decide from the primal/dual status.
      if (glp_get_prim_stat(p) == GLP_NOFEAS) res.status = core::LpStatus::kInfeasible;
      else if (glp_get_dual_stat(p) == GLP_NOFEAS) res.status = core::LpStatus::kUnbounded;
      else res.status = core::LpStatus::kError;
      break;
  }
  return res;
}

double valueOf(const core::LpResult& r) {
  switch (r.status) {
    case core::LpStatus::kOptimal: return r.value;
    case core::LpStatus::kUnbounded: return std::numeric_limits<double>::infinity();
    case core::LpStatus::kInfeasible: return -std::numeric_limits<double>::infinity();
    case core::LpStatus::kError: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// Objectives per block of maximizeBatch's parallel loop (fixed: the results do not depend on the
/// number of threads).
constexpr Index kBatchBlock = 512;

double rhsScale(const VectorXd& b) {
  const double m = b.size() > 0 ? b.cwiseAbs().maxCoeff() : 0.0;
  return std::isfinite(m) && m > 0.0 ? m : 1.0;
}

}  // namespace

core::LpResult GlpkLpSolver::maximize(const VectorXd& c, const MatrixXd& A, const VectorXd& b) {
  TUBEWALK_DEMAND(c.size() == A.cols() && A.rows() == b.size(), "GlpkLpSolver::maximize: sizes");
  if (A.rows() == 0) {
    core::LpResult r;
    r.status = c.isZero(0.0) ? core::LpStatus::kOptimal : core::LpStatus::kUnbounded;
    if (r.optimal()) r.x = VectorXd::Zero(c.size());
    return r;
  }
  // GLPK's tolerances are absolute: solve with b scaled to max|b| = 1 and scale back.
  const double sc = rhsScale(b);
  ProbPtr p = load(A, b / sc);
  ++solves_;
  core::LpResult r = solve(p.get(), c, true);
  if (r.optimal()) {
    r.value *= sc;
    r.x *= sc;
  }
  return r;
}

/// Basis cache of maximizeBatch (decision 102): per objective, its vector and the rows of its
/// last optimal basis (n rows of A, A_B invertible, multipliers λ_B = A_B⁻ᵀc ≥ 0).
struct GlpkLpSolver::BatchCache {
  struct Entry {
    VectorXd c;
    std::vector<int> rows;
  };
  MatrixXd A;
  std::vector<Entry> entries;
  void reset(const MatrixXd& a) {
    A = a;
    entries.clear();
  }
};

// glp_init_env(): 0 created, 1 already there, 2/3 failed (no memory, no thread-local storage:
// then GLPK's own first call fails as it would without the scope).
GlpkThreadScope::GlpkThreadScope() noexcept : owner_(glp_init_env() == 0) {}
GlpkThreadScope::~GlpkThreadScope() {
  if (owner_) (void)glp_free_env();
}

GlpkLpSolver::GlpkLpSolver() = default;
GlpkLpSolver::~GlpkLpSolver() = default;
GlpkLpSolver::GlpkLpSolver(const GlpkLpSolver& other) : core::LpSolver(other), solves_(other.solves_), cached_(other.cached_) {}
GlpkLpSolver& GlpkLpSolver::operator=(const GlpkLpSolver& other) {
  if (this != &other) {
    solves_ = other.solves_;
    cached_ = other.cached_;
    cache_.reset();
  }
  return *this;
}
GlpkLpSolver::GlpkLpSolver(GlpkLpSolver&&) noexcept = default;
GlpkLpSolver& GlpkLpSolver::operator=(GlpkLpSolver&&) noexcept = default;

/// Primal steps tried from the previous objective's vertex before the dual steps from an
/// objective's own stale basis (decision 155).
constexpr int kPrimalFirstSteps = 3;

/// Warm answer of one objective without GLPK (decisions 102, 152): dual simplex steps from `rows`
/// (its own cached basis or the previous objective's; may be empty), then, failing that, primal
/// steps from the previous objective's optimal vertex `last_rows` (a new objective over the same
/// A x ≤ b: that vertex is primal feasible, so this answers most support queries of a fixed
/// polytope). When `rows` is the objective's own basis and it is not optimal at this b, a few
/// primal steps from `last_rows` come first (decision 155): after a large change of b (the
/// policy iteration's first rounds) the own basis is ~7 dual pivots away, the neighbouring
/// objective's fresh vertex (a nearby direction, the same b) about 2 primal pivots. On success
/// `rows`, x and λ (≥ 0) describe the optimum.
static bool warmSolve(const MatrixXd& A, const VectorXd& b, const VectorXd& ck, std::vector<int>& rows,
                      const std::vector<int>& last_rows, double ptol, int max_steps, VectorXd& x, VectorXd& lambda) {
  const double dtol = 1e-12 * (1.0 + ck.lpNorm<Eigen::Infinity>());
  if (!rows.empty() && rows != last_rows && static_cast<Index>(last_rows.size()) == A.cols()) {
    // A zero-step dual run pivots once on failure: on a copy. The copies live in per-thread
    // buffers (decision 180: the same steps without a heap call per objective).
    thread_local std::vector<int> own, near;
    own = rows;
    if (detail::dualSimplex(A, b, ck, own, ptol, 0, x, lambda)) return true;
    near = last_rows;
    if (detail::primalSimplex(A, b, ck, near, ptol, dtol, kPrimalFirstSteps, x, lambda)) {
      lambda = lambda.cwiseMax(0.0);
      rows = near;
      return true;
    }
  }
  bool warm = !rows.empty() && detail::dualSimplex(A, b, ck, rows, ptol, max_steps, x, lambda);
  if (!warm && static_cast<Index>(last_rows.size()) == A.cols()) {
    rows = last_rows;
    warm = detail::primalSimplex(A, b, ck, rows, ptol, dtol, max_steps, x, lambda);
    if (warm) lambda = lambda.cwiseMax(0.0);
  }
  return warm;
}

void GlpkLpSolver::seedBases(const MatrixXd& A, const MatrixXd& C, const std::vector<std::vector<int>>& rows) {
  TUBEWALK_DEMAND(C.cols() == A.cols() && static_cast<Index>(rows.size()) == C.rows(), "GlpkLpSolver::seedBases: sizes");
  const Index n = A.cols();
  if (!cache_) cache_ = std::make_unique<BatchCache>();
  BatchCache& cache = *cache_;
  if (cache.A.rows() != A.rows() || cache.A.cols() != A.cols() || cache.A != A) cache.reset(A);
  if (static_cast<Index>(cache.entries.size()) < C.rows()) cache.entries.resize(static_cast<std::size_t>(C.rows()));
  for (Index k = 0; k < C.rows(); ++k) {
    const std::vector<int>& r = rows[static_cast<std::size_t>(k)];
    if (static_cast<Index>(r.size()) != n ||
        !std::all_of(r.begin(), r.end(), [&](int i) { return i >= 0 && i < A.rows(); }))
      continue;
    BatchCache::Entry& e = cache.entries[static_cast<std::size_t>(k)];
    const VectorXd ck = C.row(k).transpose();
    if (static_cast<Index>(e.rows.size()) == n && e.c == ck) continue;  // its own basis stays
    e.c = ck;
    e.rows = r;
  }
}

VectorXd GlpkLpSolver::maximizeBatch(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, MatrixXd* duals) {
  return batch(C, A, b, duals, nullptr);
}

VectorXd GlpkLpSolver::maximizeBatch(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, SparseDuals* duals) {
  return batch(C, A, b, nullptr, duals);
}

VectorXd GlpkLpSolver::batch(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, MatrixXd* duals,
                             SparseDuals* sparse) {
  TUBEWALK_DEMAND(C.cols() == A.cols() && A.rows() == b.size(), "GlpkLpSolver::maximizeBatch: sizes");
  VectorXd out(C.rows());
  if (duals != nullptr) duals->setZero(C.rows(), A.rows());
  if (sparse != nullptr) {
    sparse->rows = C.rows();
    sparse->cols = A.rows();
    sparse->start.assign(static_cast<std::size_t>(C.rows()) + 1, 0);
    sparse->index.clear();
    sparse->values.clear();
  }
  if (C.rows() == 0) return out;
  if (A.rows() == 0) {
    for (Index k = 0; k < C.rows(); ++k)
      out[k] = C.row(k).isZero(0.0) ? 0.0 : std::numeric_limits<double>::infinity();
    return out;
  }
  const Index n = A.cols();
  const int r = static_cast<int>(A.rows());
  if (!cache_) cache_ = std::make_unique<BatchCache>();
  BatchCache& cache = *cache_;
  if (cache.A.rows() != A.rows() || cache.A.cols() != A.cols() || cache.A != A) cache.reset(A);
  if (static_cast<Index>(cache.entries.size()) < C.rows()) cache.entries.resize(static_cast<std::size_t>(C.rows()));
  const double sc = rhsScale(b);
  // Primal feasibility of a warm basis: GLPK's own bound tolerance is 1e-7 on the scaled
  // problem; the warm path accepts only far smaller residuals, so it never answers looser.
  const double ptol = 1e-10 * sc;
  const bool b_finite = b.allFinite();
  constexpr int kMaxSteps = 40;
  // Objectives in fixed blocks, in parallel (decision 152): each block has its own GLPK problem
  // (loaded on its first objective the warm path cannot answer) and its own chain of previous
  // bases; a block writes only its own objectives' values, cache entries and multipliers. The
  // blocks do not depend on the number of threads, so neither do the results.
  const long blocks = static_cast<long>((C.rows() + kBatchBlock - 1) / kBatchBlock);
  std::vector<long> block_solves(static_cast<std::size_t>(blocks), 0), block_cached(static_cast<std::size_t>(blocks), 0);
  // Sparse multipliers (decision 166): each block keeps its objectives' non-zero (row, λ) pairs,
  // concatenated in block order afterwards.
  std::vector<std::vector<std::pair<int, double>>> block_pairs(sparse != nullptr ? static_cast<std::size_t>(blocks) : 0);
  auto block = [&](long bk) {
    // A worker thread's GLPK environment, made when the block first needs GLPK (decision 180: a
    // block the warm path answers alone never makes one) and freed after the problem below.
    std::optional<GlpkThreadScope> scope;
    ProbPtr p;
    std::vector<int> last_rows;  // the previous objective's optimal basis (a start for new entries)
    std::vector<int> rows;       // the current objective's basis (one buffer for the block)
    VectorXd x, lambda, ck(n);
    const Index k0 = bk * kBatchBlock, k1 = std::min<Index>(k0 + kBatchBlock, C.rows());
    long& nsolves = block_solves[static_cast<std::size_t>(bk)];
    long& ncached = block_cached[static_cast<std::size_t>(bk)];
    std::vector<std::pair<int, double>>* pairs = sparse != nullptr ? &block_pairs[static_cast<std::size_t>(bk)] : nullptr;
    // The non-zero entries of objective k's row of the dense matrix, in ascending row order.
    auto keep = [&](Index k, std::size_t from) {
      std::sort(pairs->begin() + static_cast<std::ptrdiff_t>(from), pairs->end(),
                [](const auto& u, const auto& v) { return u.first < v.first; });
      sparse->start[static_cast<std::size_t>(k) + 1] = static_cast<int>(pairs->size() - from);
    };
    for (Index k = k0; k < k1; ++k) {
      ++nsolves;
      BatchCache::Entry& e = cache.entries[static_cast<std::size_t>(k)];
      ck = C.row(k).transpose();
      if (b_finite) {
        rows.clear();
        if (static_cast<Index>(e.rows.size()) == n && e.c == ck) rows = e.rows;
        else if (static_cast<Index>(last_rows.size()) == n) rows = last_rows;
        const bool warm = warmSolve(A, b, ck, rows, last_rows, ptol, kMaxSteps, x, lambda);
        if (warm) {
          ++ncached;
          out[k] = ck.dot(x);
          if (duals != nullptr)
            for (Index i = 0; i < n; ++i) (*duals)(k, rows[static_cast<std::size_t>(i)]) = lambda[i];
          if (pairs != nullptr) {
            const std::size_t from = pairs->size();
            for (Index i = 0; i < n; ++i)
              if (lambda[i] != 0.0) pairs->emplace_back(rows[static_cast<std::size_t>(i)], lambda[i]);
            keep(k, from);
          }
          e.c = ck;
          e.rows = rows;
          last_rows.swap(rows);
          continue;
        }
      }
      if (!scope) scope.emplace();
      if (!p) p = load(A, b / sc);
      const core::LpResult res = solve(p.get(), ck, false);
      out[k] = valueOf(res) * sc;
      e.rows.clear();
      if (res.status != core::LpStatus::kOptimal) {
        glp_std_basis(p.get());
        continue;
      }
      if (duals != nullptr)
        for (int i = 1; i <= r; ++i) (*duals)(k, i - 1) = std::max(0.0, glp_get_row_dual(p.get(), i));
      if (pairs != nullptr) {
        const std::size_t from = pairs->size();
        for (int i = 1; i <= r; ++i) {
          const double v = std::max(0.0, glp_get_row_dual(p.get(), i));
          if (v != 0.0) pairs->emplace_back(i - 1, v);
        }
        keep(k, from);
      }
      // Keep the optimal basis when it is a vertex basis (every column basic, n rows nonbasic).
      bool vertex = true;
      for (int j = 1; j <= static_cast<int>(n) && vertex; ++j) vertex = glp_get_col_stat(p.get(), j) == GLP_BS;
      if (!vertex) continue;
      rows.clear();
      for (int i = 1; i <= r; ++i)
        if (glp_get_row_stat(p.get(), i) != GLP_BS) rows.push_back(i - 1);
      if (static_cast<Index>(rows.size()) != n) continue;
      e.c = ck;
      e.rows = rows;
      last_rows.swap(rows);
    }
  };
  if (blocks == 1) block(0);
  else detail::parallelFor(blocks, block);
  for (long bk = 0; bk < blocks; ++bk) {
    solves_ += block_solves[static_cast<std::size_t>(bk)];
    cached_ += block_cached[static_cast<std::size_t>(bk)];
  }
  if (sparse != nullptr) {
    for (std::size_t k = 1; k < sparse->start.size(); ++k) sparse->start[k] += sparse->start[k - 1];
    sparse->index.reserve(static_cast<std::size_t>(sparse->start.back()));
    sparse->values.reserve(static_cast<std::size_t>(sparse->start.back()));
    for (const auto& pairs : block_pairs)
      for (const auto& [i, v] : pairs) {
        sparse->index.push_back(i);
        sparse->values.push_back(v);
      }
  }
  return out;
}

bool detail::GroupMaxBatch::groupMax(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, const std::vector<int>& group,
                                     const VectorXd& offset, Index groups, VectorXd& out) {
  TUBEWALK_DEMAND(C.cols() == A.cols() && A.rows() == b.size() && static_cast<Index>(group.size()) == C.rows() &&
                      offset.size() == C.rows(),
                  "GroupMaxBatch::groupMax: sizes");
  out = VectorXd::Constant(groups, -std::numeric_limits<double>::infinity());
  const Index n = A.cols();
  const int r = static_cast<int>(A.rows());
  if (C.rows() == 0) return true;
  if (A.rows() == 0 || !b.allFinite()) return false;  // not the RPI's case: no bounds, no skipping
  if (A_.rows() != A.rows() || A_.cols() != A.cols() || A_ != A) {
    A_ = A;
    entries_.clear();
  }
  if (static_cast<Index>(entries_.size()) < C.rows()) entries_.resize(static_cast<std::size_t>(C.rows()));
  // Objectives of each group (in index order).
  std::vector<std::vector<Index>> members(static_cast<std::size_t>(groups));
  for (Index k = 0; k < C.rows(); ++k) {
    TUBEWALK_DEMAND(group[static_cast<std::size_t>(k)] >= 0 && group[static_cast<std::size_t>(k)] < groups,
                    "GroupMaxBatch::groupMax: group index");
    members[static_cast<std::size_t>(group[static_cast<std::size_t>(k)])].push_back(k);
  }
  const double sc = rhsScale(b);
  const double ptol = 1e-10 * sc;
  constexpr int kMaxSteps = 40;
  constexpr Index kGroupBlock = 16;
  const long blocks = static_cast<long>((groups + kGroupBlock - 1) / kGroupBlock);
  std::vector<long> nsolved(static_cast<std::size_t>(blocks), 0), nskipped(static_cast<std::size_t>(blocks), 0);
  std::vector<char> failed(static_cast<std::size_t>(blocks), 0);
  detail::parallelFor(blocks, [&](long bk) {
    std::optional<GlpkThreadScope> scope;  // made on the block's first GLPK call (decision 180)
    ProbPtr p;
    std::vector<int> last_rows, rows;
    VectorXd x, lambda, ck(n);
    // One objective: its value (NaN when not optimal), keeping its basis and multipliers.
    auto solveOne = [&](Index k) -> double {
      Entry& e = entries_[static_cast<std::size_t>(k)];
      ck = C.row(k).transpose();
      rows.clear();
      const bool own = static_cast<Index>(e.rows.size()) == n && e.c == ck;
      if (own) rows = e.rows;
      else if (static_cast<Index>(last_rows.size()) == n) rows = last_rows;
      const bool warm = warmSolve(A, b, ck, rows, last_rows, ptol, kMaxSteps, x, lambda);
      if (warm) {
        e.c = ck;
        e.rows = rows;
        e.lambda = lambda;
        last_rows.swap(rows);
        return ck.dot(x);
      }
      if (!scope) scope.emplace();
      if (!p) p = load(A, b / sc);
      const core::LpResult res = solve(p.get(), ck, false);
      e.rows.clear();
      if (res.status != core::LpStatus::kOptimal) {
        glp_std_basis(p.get());
        return std::numeric_limits<double>::quiet_NaN();
      }
      bool vertex = true;
      for (int j = 1; j <= static_cast<int>(n) && vertex; ++j) vertex = glp_get_col_stat(p.get(), j) == GLP_BS;
      if (vertex) {
        std::vector<int> basis;
        for (int i = 1; i <= r; ++i)
          if (glp_get_row_stat(p.get(), i) != GLP_BS) basis.push_back(i - 1);
        if (static_cast<Index>(basis.size()) == n) {
          e.c = ck;
          e.lambda.resize(n);
          for (Index i = 0; i < n; ++i) e.lambda[i] = std::max(0.0, glp_get_row_dual(p.get(), basis[static_cast<std::size_t>(i)] + 1));
          e.rows = basis;
          last_rows = std::move(basis);
        }
      }
      return res.value * sc;
    };
    const Index g0 = bk * kGroupBlock, g1 = std::min<Index>(g0 + kGroupBlock, groups);
    std::vector<std::pair<double, Index>> order;
    for (Index g = g0; g < g1; ++g) {
      // Upper bounds from the cached bases (+inf without one), largest first.
      order.clear();
      for (Index k : members[static_cast<std::size_t>(g)]) {
        const Entry& e = entries_[static_cast<std::size_t>(k)];
        double ub = std::numeric_limits<double>::infinity();
        if (static_cast<Index>(e.rows.size()) == n && e.lambda.size() == n && e.c == C.row(k).transpose()) {
          ub = 0.0;
          for (Index i = 0; i < n; ++i) ub += e.lambda[i] * b[e.rows[static_cast<std::size_t>(i)]];
        }
        order.emplace_back(ub + offset[k], k);
      }
      std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& c) { return a.first > c.first; });
      double best = -std::numeric_limits<double>::infinity();
      for (const auto& [bound, k] : order) {
        // The bound's rounding and the multipliers' residual (‖A_Bᵀλ − c‖ ≤ 1e-11 (1 + ‖c‖), decision
        // 102) are far below the margin: an objective skipped here is below the best found.
        if (std::isfinite(bound) && bound + 1e-9 * (1.0 + std::abs(best)) < best) {
          ++nskipped[static_cast<std::size_t>(bk)];
          continue;
        }
        ++nsolved[static_cast<std::size_t>(bk)];
        const double v = solveOne(k);
        if (!std::isfinite(v)) {
          failed[static_cast<std::size_t>(bk)] = 1;
          return;
        }
        best = std::max(best, v + offset[k]);
      }
      out[g] = best;
    }
  });
  for (long bk = 0; bk < blocks; ++bk) {
    solved_ += nsolved[static_cast<std::size_t>(bk)];
    skipped_ += nskipped[static_cast<std::size_t>(bk)];
    if (failed[static_cast<std::size_t>(bk)] != 0) return false;
  }
  return true;
}

std::vector<std::vector<int>> detail::GroupMaxBatch::bases(const MatrixXd& C) const {
  std::vector<std::vector<int>> out(static_cast<std::size_t>(C.rows()));
  const Index n = A_.cols();
  for (Index k = 0; k < C.rows() && k < static_cast<Index>(entries_.size()); ++k) {
    const Entry& e = entries_[static_cast<std::size_t>(k)];
    if (static_cast<Index>(e.rows.size()) == n && C.cols() == n && e.c == C.row(k).transpose()) out[static_cast<std::size_t>(k)] = e.rows;
  }
  return out;
}

VectorXd maximizeRows(core::LpSolver& lp, const MatrixXd& C, const MatrixXd& A, const VectorXd& b) {
  if (auto* g = dynamic_cast<GlpkLpSolver*>(&lp)) return g->maximizeBatch(C, A, b);
  VectorXd out(C.rows());
  for (Index k = 0; k < C.rows(); ++k) out[k] = valueOf(lp.maximize(C.row(k).transpose(), A, b));
  return out;
}

}  // namespace tubewalk::design
