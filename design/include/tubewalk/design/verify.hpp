#pragma once
/// @file verify.hpp
/// Verification of set and LMI certificates in arithmetic that survives rounding (issue 12,
/// decision 51). Everything here returns bounds that hold for the exact real numbers of the
/// stored data (the doubles of the artifact taken as exact), whatever rounding the floating-point
/// solvers did:
/// - products of stored matrices are enclosed in interval arithmetic with outward rounding
///   (core::Interval);
/// - a support function max cᵀx over {H x ≤ h} is bounded from above by weak LP duality with a
///   solver's multipliers y ≥ 0 (any y ≥ 0 gives a valid bound, the solver only makes it tight):
///   cᵀx = yᵀH x + rᵀx ≤ yᵀh + max_{x∈B} rᵀx with r = c − Hᵀy enclosed in intervals and B a proved
///   bounding box of the polytope (Neumaier & Shcherbina 2004);
/// - λ_min of a symmetric interval matrix is bounded from below by a floating-point Cholesky
///   factorisation of mid − sI with Demmel's backward-error bound and the radius in Frobenius norm.
/// A check "holds with relative slack σ" means value ≤ bound − σ·max(|bound|, floor) for every row.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tubewalk/core/interval.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::design::verified {

using IVector = Eigen::Matrix<core::Interval, Eigen::Dynamic, 1>;
using IMatrix = Eigen::Matrix<core::Interval, Eigen::Dynamic, Eigen::Dynamic>;

/// Degenerate interval copies (exact).
[[nodiscard]] IMatrix toInterval(const MatrixXd& M);
[[nodiscard]] IVector toInterval(const VectorXd& v);
/// Interval products with outward rounding (sizes must agree).
[[nodiscard]] IMatrix mul(const IMatrix& A, const IMatrix& B);
[[nodiscard]] IVector mul(const IMatrix& A, const IVector& x);
/// Upper bound of max over the box of cᵀw for every c in the interval vector (exact for a box).
[[nodiscard]] double boxSupportUpper(const core::Box& W, const IVector& c);
/// The box widened outward by rel·|end| + abs on each end (a sound cover of its own rounding).
[[nodiscard]] core::Box inflated(const core::Box& W, double rel, double abs);

/// Proved lower bound of λ_min(M) for every symmetric matrix in the interval matrix M (the
/// midpoint is symmetrised); −inf when no bound could be proved.
[[nodiscard]] double minEigenvalueLowerBound(const IMatrix& M);

/// Proved lower bound of λ_min(P_k − ΦᵀP_jΦ − L − KᵀRK), Φ = A − BK, for the stored doubles.
[[nodiscard]] double decreaseMarginLowerBound(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K,
                                              const MatrixXd& Pk, const MatrixXd& Pj, const MatrixXd& L,
                                              const MatrixXd& R);

/// A polytope {H x ≤ h} with a proved bounding box, answering proved upper bounds of its support
/// function. Construction needs 0 ∈ S (h ≥ 0 exactly) and S bounded; otherwise ok() is false and
/// why() says what failed. One GLPK problem, warm-started across queries. Not thread-safe: one
/// object per thread.
class VerifiedPolytope {
 public:
  explicit VerifiedPolytope(const core::HPolytope& S);
  ~VerifiedPolytope();
  VerifiedPolytope(const VerifiedPolytope&) = delete;
  VerifiedPolytope& operator=(const VerifiedPolytope&) = delete;
  VerifiedPolytope(VerifiedPolytope&&) noexcept;
  VerifiedPolytope& operator=(VerifiedPolytope&&) noexcept;

  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] const std::string& why() const { return why_; }
  /// Proved box containing S (valid when ok()).
  [[nodiscard]] const core::Box& box() const { return box_; }
  /// Proved upper bound of max_{x∈S} cᵀx for every c in the interval vector (+inf if not ok()).
  [[nodiscard]] double supportUpper(const IVector& c);
  [[nodiscard]] double supportUpper(const VectorXd& c) { return supportUpper(toInterval(c)); }
  /// LPs solved so far.
  [[nodiscard]] long solves() const { return solves_; }
  /// The multipliers y ≥ 0 of the support LP in the direction mid(c) that supportUpper uses (zero
  /// when the LP failed), as (row, value) pairs of the non-zero ones in row order.
  [[nodiscard]] std::vector<std::pair<int, double>> multipliers(const IVector& c);
  /// Proved upper bound of max_{x∈S} cᵀx from any multipliers y ≥ 0 (pairs as above) and a proved
  /// box B ⊇ S: yᵀh + max_{x∈B} (c − Hᵀy)ᵀx, or the box's own bound when smaller. What
  /// supportUpper returns for its own multipliers and the proved box.
  [[nodiscard]] static double dualBound(const core::HPolytope& S, const std::vector<std::pair<int, double>>& y,
                                        const IVector& c, const core::Box& B);

 private:
  double boundWith(const IVector& c, const core::Box& B);
  void* prob_ = nullptr;  // glp_prob*
  core::HPolytope S_;
  core::Box box_;
  bool ok_ = false;
  std::string why_;
  long solves_ = 0;
  std::vector<int> rows_;  ///< last vertex basis of S (warm start of the next query)
};

/// Outcome of a verified family of inequalities value_r ≤ bound_r.
struct CheckResult {
  bool holds = false;          ///< every row holds with the required relative slack
  double worst_slack = 0.0;    ///< min over rows of (bound − value) / max(|bound|, floor)
  long checks = 0;             ///< inequalities checked
  std::string where;           ///< the row with the worst slack
};

/// Proved RPI check of Z = {T e ≤ c} for e⁺ ∈ Φ_{i,v} e ⊕ W_i (every node i, every loop v):
/// h_Z(Φᵀt_r) + h_{W_i}(t_r) ≤ c_r with relative slack `slack` for every row r.
[[nodiscard]] CheckResult rpiCheck(const core::HPolytope& Z, const std::vector<std::vector<IMatrix>>& loops,
                                   const std::vector<core::Box>& W, double slack);

/// rpiCheck of Z and, while that fails, of Z_s = {T e ≤ (1 + s) c} for s in `inflations` in order:
/// the first that holds, with its s; when none does, the check of Z itself (s = 0). Every support
/// LP is solved once, for Z: its multipliers bound the support of each Z_s too (any y ≥ 0 gives a
/// valid bound, and the optimal y of Z is optimal for Z_s, whose right-hand side is only scaled),
/// with Z_s's own proved box. The rows are checked in parallel, in fixed blocks of rows with one
/// VerifiedPolytope each, so the result does not depend on the number of threads.
/// Multipliers of the support LPs of a polytope with rows H, one list (row, y ≥ 0) per query
/// c = Φ_{i,v}ᵀ h_r, in rpiCheckInflated's order (row r, then node index i, then loop v).
/// Any y ≥ 0 bounds the support of every polytope {H e ≤ b} (weak duality with its own proved
/// box), and the optimal y of one right-hand side is optimal for its positive multiples: the
/// invariance check of X_f(i) = α_i Z_x takes them instead of solving its LPs (decision 161).
struct SupportMultipliers {
  MatrixXd H;
  std::vector<std::size_t> loops_per_node;
  std::vector<std::vector<std::pair<int, double>>> y;
};

struct InflatedCheck {
  CheckResult check;
  double inflation = 0.0;
  SupportMultipliers multipliers;  ///< of Z's support LPs (valid for Z_s and α Z_s too)
};
[[nodiscard]] InflatedCheck rpiCheckInflated(const core::HPolytope& Z, const std::vector<std::vector<IMatrix>>& loops,
                                             const std::vector<core::Box>& W, double slack,
                                             const std::vector<double>& inflations);

/// Proved RPI check of a per-node tube family Z_i = {T e ≤ c_i} on a graph (decision 131): for every
/// node index i, successor index j ∈ successors[i], loop v of node i and row r of Z_j,
/// h_{Z_i}(Φ_{i,v}ᵀ t_r) + h_{W_i}(t_r) ≤ c_{j,r} with relative slack `slack` (Φ_{i,v} Z_i ⊕ W_i ⊆ Z_j).
[[nodiscard]] CheckResult graphRpiCheck(const std::vector<core::HPolytope>& sets,
                                        const std::vector<std::vector<IMatrix>>& loops,
                                        const std::vector<core::Box>& W,
                                        const std::vector<std::vector<int>>& successors, double slack);

/// Proved invariance of a family: Φ_{i,v} X(i) ⊆ X(j) for every successor index j of i and loop v
/// (relative slack on each row of X(j)); sets must contain 0 and be bounded. With `hint`, the
/// queries of a node i and successor j whose sets both have the rows hint->H (and as many loops
/// of node i as the hint) are bounded with the hint's multipliers instead of LPs (decision 161):
/// the bound is as rigorous (outward-rounded weak duality over X(i)'s proved box) and, for loops
/// equal to the hint's, as tight as a fresh LP's up to its residual; other queries solve LPs.
[[nodiscard]] CheckResult invarianceCheck(const std::vector<core::HPolytope>& sets,
                                          const std::vector<std::vector<IMatrix>>& loops,
                                          const std::vector<std::vector<int>>& successors, double slack,
                                          const SupportMultipliers* hint = nullptr);

/// Proved containment S ⊆ C = {G x ≤ g} with relative slack on each row of C.
[[nodiscard]] CheckResult containmentCheck(const core::HPolytope& S, const core::HPolytope& C, double slack);

/// The closed loop A − B K of stored doubles, enclosed in intervals (what the checks above take).
[[nodiscard]] IMatrix closedLoopEnclosure(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K);

}  // namespace tubewalk::design::verified
