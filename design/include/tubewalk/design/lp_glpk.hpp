#pragma once
/// @file lp_glpk.hpp
/// GLPK backend of core::LpSolver (simplex, terminal output off). One object per thread: an
/// object holds no GLPK state between calls (maximizeBatch keeps a plain basis cache, see
/// there), so distinct objects can be used from distinct threads at the same time. A thread
/// that uses GLPK and ends before the process holds a GlpkThreadScope (below) around that work.
#include <memory>
#include <string>
#include <vector>

#include "tubewalk/core/lp.hpp"

namespace tubewalk::design {

/// GLPK keeps one environment per thread (created by the thread's first GLPK call: 176 B and a
/// 10 KB buffer) and frees it only in glp_free_env(), so a thread that used GLPK and ends leaks
/// it (LeakSanitizer reports it; decision 116). A GlpkThreadScope creates the calling thread's
/// environment when the thread has none and then frees it on destruction: put one at the top of
/// a thread you start (or of a parallel task body) that solves LPs. glp_free_env() frees every
/// GLPK object created on the thread since, so none may outlive the scope; GlpkLpSolver holds
/// none between calls and may. When the thread already had an environment (created before the
/// scope, by other code of the thread), the scope leaves it alone (owner() is false), so nested
/// scopes and a scope in a task on a worker thread that ran GLPK before are safe.
class GlpkThreadScope {
 public:
  GlpkThreadScope() noexcept;
  ~GlpkThreadScope();
  GlpkThreadScope(const GlpkThreadScope&) = delete;
  GlpkThreadScope& operator=(const GlpkThreadScope&) = delete;
  GlpkThreadScope(GlpkThreadScope&&) = delete;
  GlpkThreadScope& operator=(GlpkThreadScope&&) = delete;
  /// True when this scope created the thread's environment (and frees it).
  [[nodiscard]] bool owner() const { return owner_; }

 private:
  bool owner_ = false;
};

class GlpkLpSolver final : public core::LpSolver {
 public:
  GlpkLpSolver();
  ~GlpkLpSolver() override;
  /// A copy starts with an empty basis cache (the cache is never shared between objects).
  GlpkLpSolver(const GlpkLpSolver& other);
  GlpkLpSolver& operator=(const GlpkLpSolver& other);
  GlpkLpSolver(GlpkLpSolver&&) noexcept;
  GlpkLpSolver& operator=(GlpkLpSolver&&) noexcept;
  /// max cᵀx s.t. A x ≤ b, x free.
  core::LpResult maximize(const VectorXd& c, const MatrixXd& A, const VectorXd& b) override;
  /// max c_kᵀx s.t. A x ≤ b for every row c_k of C (k×n), sharing the constraint matrix and
  /// warm-starting each solve from the previous basis. values(k) = optimum, +inf unbounded,
  /// −inf infeasible, NaN solver error. Returns values. With `duals`, row k of *duals (k×r) holds
  /// the optimal multipliers λ ≥ 0 of the constraints (Aᵀλ = c_k, λᵀb = value) when optimal.
  ///
  /// Basis cache (decision 102): the optimal basis of objective k (the n rows of A active at the
  /// optimum, with their multipliers λ_B ≥ 0, A_Bᵀλ_B = c_k) is kept across calls with the same
  /// A and the same c_k; it stays dual feasible for every b, so the next call only solves
  /// A_B x = b_B and accepts the basis when x is primal feasible (max(A x − b) ≤ 1e-10·max|b|):
  /// then x is optimal and the value cᵀx. Otherwise GLPK solves (warm) and the new basis is
  /// cached. The template RPI iteration changes b only, and few bases change between its steps.
  VectorXd maximizeBatch(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, MatrixXd* duals = nullptr);
  /// The multipliers of maximizeBatch in compressed rows (decision 166): objective k's non-zero
  /// λ_i are values[start[k] .. start[k + 1]) at constraint rows index[...], ascending, the same
  /// numbers as the non-zero entries of the dense k×r matrix (without its zeroed k·r doubles).
  struct SparseDuals {
    Index rows = 0, cols = 0;
    std::vector<int> start;  ///< rows + 1 offsets
    std::vector<int> index;
    std::vector<double> values;
  };
  VectorXd maximizeBatch(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, SparseDuals* duals);
  /// Starts maximizeBatch's basis cache for the objectives C (rows) over A with the bases `rows`
  /// (n row indices of A each, e.g. another solver's optimal bases of the same objectives at an
  /// earlier b): objective k without a cached basis of its own for this A and C_k gets rows[k]
  /// (skipped when rows[k] is not n valid indices). A start only: every answer is still checked
  /// optimal at its b (decision 158).
  void seedBases(const MatrixXd& A, const MatrixXd& C, const std::vector<std::vector<int>>& rows);
  [[nodiscard]] std::string name() const override { return "glpk"; }
  /// LPs solved so far by this object (by GLPK or from the basis cache).
  [[nodiscard]] long solves() const { return solves_; }
  /// Of those, the LPs answered from maximizeBatch's basis cache without GLPK.
  [[nodiscard]] long cachedSolves() const { return cached_; }

 private:
  struct BatchCache;
  VectorXd batch(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, MatrixXd* dense, SparseDuals* sparse);
  long solves_ = 0;
  long cached_ = 0;
  std::unique_ptr<BatchCache> cache_;
};

/// Values of max C_kᵀx s.t. A x ≤ b with any LpSolver: batched when `lp` is a GlpkLpSolver,
/// otherwise one maximize per row. +inf unbounded, −inf infeasible, NaN error.
[[nodiscard]] VectorXd maximizeRows(core::LpSolver& lp, const MatrixXd& C, const MatrixXd& A, const VectorXd& b);

}  // namespace tubewalk::design
