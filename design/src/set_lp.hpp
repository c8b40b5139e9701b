#pragma once
/// @file set_lp.hpp (private to design)
/// A polytope {x : f_kᵀ x ≤ g_k} held in one GLPK problem that grows row by row: the support
/// function max cᵀx over it is solved warm from the previous basis, rows are appended without
/// rebuilding, and a row can be dropped (made free) in place. The maximal admissible invariant
/// set computation (moas.cpp) asks thousands of such LPs on one slowly growing set; reloading the
/// whole matrix for every LP (core::LpSolver) dominated its time.
///
/// Numerics as in GlpkLpSolver (decision 34): the right-hand side is divided by a fixed scale so
/// that GLPK's absolute tolerances see numbers of order 1; no glp_scale_prob; terminal output off.
#include <memory>
#include <vector>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/core/types.hpp"

struct glp_prob;

namespace tubewalk::design {

/// The polytope {x ∈ ℝⁿ : f_qᵀx ≤ g_q for every q with keep[q]} (rows in their order).
core::HPolytope keptRows(Index n, const std::vector<VectorXd>& f, const std::vector<double>& g,
                         const std::vector<bool>& keep);

class GrowingPolytope {
 public:
  /// Empty row list in ℝⁿ; `rhs_scale` > 0 divides every right-hand side inside GLPK.
  GrowingPolytope(Index n, double rhs_scale);
  ~GrowingPolytope();
  GrowingPolytope(GrowingPolytope&&) noexcept;
  GrowingPolytope& operator=(GrowingPolytope&&) noexcept;
  GrowingPolytope(const GrowingPolytope&) = delete;
  GrowingPolytope& operator=(const GrowingPolytope&) = delete;

  [[nodiscard]] Index dim() const { return n_; }
  /// Rows in use (dropped rows excluded).
  [[nodiscard]] Index rows() const { return active_; }

  /// Appends fᵀx ≤ g (f of size n, nonzero). Returns the row's handle.
  int addRow(const VectorXd& f, double g);
  /// max cᵀx over the active rows: +inf unbounded, −inf infeasible, NaN solver error.
  /// No active row: 0 for c = 0, else +inf. With `x`, the maximiser when the value is finite.
  double maximize(const VectorXd& c, VectorXd* x = nullptr);
  /// Replaces row k by fᵀx ≤ g in place (the basis is kept: a warm start when few rows change).
  void setRow(int k, const VectorXd& f, double g);
  /// max f_kᵀx over the other active rows and f_kᵀx ≤ g_k + relax (bounded probe of whether
  /// row k is implied by the others).
  double maximizeRelaxed(int k, double relax);
  /// Drops row k (it no longer constrains).
  void drop(int k);
  [[nodiscard]] bool active(int k) const { return alive_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const VectorXd& normal(int k) const { return f_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] double bound(int k) const { return g_[static_cast<std::size_t>(k)]; }
  /// Handles of the active rows, in insertion order.
  [[nodiscard]] std::vector<int> activeRows() const;
  /// A fresh problem with the active rows only (dropped rows stay in GLPK as free rows until
  /// then). `new_handle[k]` (if given) is row k's handle in the result, −1 if it was dropped.
  [[nodiscard]] GrowingPolytope compacted(std::vector<int>* new_handle = nullptr) const;
  /// The active rows as a polytope, in insertion order.
  [[nodiscard]] core::HPolytope polytope() const;
  /// Rows ever added (handles are 0..handles()−1).
  [[nodiscard]] int handles() const { return static_cast<int>(f_.size()); }
  /// LPs solved by this object.
  [[nodiscard]] long solves() const { return solves_; }

 private:
  double solve(const VectorXd& c, VectorXd* x);
  void loadRow(int row, const VectorXd& f, double g);

  Index n_;
  double scale_;
  Index active_ = 0;
  long solves_ = 0;
  glp_prob* prob_ = nullptr;
  std::vector<VectorXd> f_;
  std::vector<double> g_;
  std::vector<bool> alive_;
  // Warm path of maximize() (decision 108): the active rows as a dense matrix (rebuilt after a
  // change) and the handles of the last optimal vertex basis, for primal simplex steps from it.
  bool dense_valid_ = false;
  MatrixXd A_;
  VectorXd b_;
  std::vector<int> dense_handle_;   ///< dense row -> handle
  std::vector<int> basis_;          ///< handles of the last optimal vertex basis (n of them) or empty
  long warm_solves_ = 0;

 public:
  /// LPs of maximize() answered by the warm primal simplex steps (the rest went to GLPK).
  [[nodiscard]] long warmSolves() const { return warm_solves_; }
};

}  // namespace tubewalk::design
