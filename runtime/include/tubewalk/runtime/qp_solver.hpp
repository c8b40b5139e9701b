#pragma once
/// @file qp_solver.hpp
/// Structured interior-point solver for StageQp (qp.hpp).
///
/// Method: primal-dual interior point with Mehrotra predictor-corrector. Every inequality is
/// written v_j(z) ≥ 0 with a slack s_j and multiplier λ_j. One iteration eliminates s and λ,
/// which leaves an equality-constrained LQ problem in the step (dx, du) whose Hessian is the
/// stage Hessian plus Σ (λ_j/s_j) ∇v_j ∇v_jᵀ (diagonal for boxes, H0ᵀWH0 at stage 0, HfᵀWHf
/// and the eliminated ℓ₁ epigraph variable at stage N). That LQ is solved by one backward
/// Riccati factorisation (P_i, K_i, chol(R_i + B_iᵀP_{i+1}B_i)) and two cheap vector sweeps
/// (affine predictor, then combined corrector): O(N (n³ + n²m)) flops per iteration.
/// Everything is sized at setup(); solve() is noexcept and never allocates.
#include <tubewalk/runtime/qp.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tubewalk::runtime {

/// Solver for StageQp<Scalar, NX, NU, NH, NC0, NCF>. Model/data split: setup() sizes the
/// workspace (may allocate), solve() only writes into it.
template <class Scalar_, int NX, int NU, int NH, int NC0 = 40, int NCF = 64>
class QpSolver {
 public:
  using Scalar = Scalar_;
  using Problem = StageQp<Scalar, NX, NU, NH, NC0, NCF>;
  using Solution = StageQpSolution<Scalar, NX, NU, NH, NC0, NCF>;

  QpSolver() = default;
  /// Same as setup(dims, settings).
  explicit QpSolver(const QpDims& dims, const QpSettings& settings = {}) { setup(dims, settings); }

  /// Sizes the workspace. Throws std::invalid_argument when dims contradict the fixed template
  /// sizes or are not positive, or when settings.validate() fails. May allocate.
  void setup(const QpDims& dims, const QpSettings& settings = {});

  /// Solves `qp`. kCold starts from a fixed interior point, kShifted from the previous solution
  /// moved one stage forward (x_i ← x_{i+1}, u_i ← u_{i+1}, multipliers alike, last stage
  /// repeated), kPrevious from the previous solution as is; without a previous usable solution
  /// a warm request starts cold. On kSolved / kMaxIterations the solution is replaced; on any
  /// other status solution() keeps the previous one. Never allocates, never throws.
  SolveStatus solve(const Problem& qp, WarmStart warm = WarmStart::kCold) noexcept;

  /// Last usable solution (primal and multipliers).
  [[nodiscard]] const Solution& solution() const noexcept { return sol_; }
  /// Summary of the last call to solve().
  [[nodiscard]] const QpInfo& info() const noexcept { return info_; }
  [[nodiscard]] const QpSettings& settings() const noexcept { return settings_; }
  /// Changes the iteration budget (≥ 1) without a new setup.
  void setIterationBudget(int max_iterations) noexcept { settings_.max_iterations = max_iterations < 1 ? 1 : max_iterations; }
  /// Changes the KKT tolerance (> 0) without a new setup.
  void setTolerance(double tolerance) noexcept { if (tolerance > 0.0) settings_.tolerance = tolerance; }
  [[nodiscard]] const QpDims& dims() const noexcept { return dims_; }

 private:
  // The implementation follows below this class (same header).
  using VecX = Eigen::Matrix<Scalar, NX, 1>;
  using VecU = Eigen::Matrix<Scalar, NU, 1>;
  using MatXX = Eigen::Matrix<Scalar, NX, NX>;
  using MatXU = Eigen::Matrix<Scalar, NX, NU>;
  using MatUX = Eigen::Matrix<Scalar, NU, NX>;
  using MatUU = Eigen::Matrix<Scalar, NU, NU>;
  using VecC0 = Eigen::Matrix<Scalar, NC0, 1>;
  using VecCf = Eigen::Matrix<Scalar, NCF, 1>;
  template <class T>
  using Stages = detail::StageArray<T, NH>;
  template <class T>
  using Nodes = detail::StageArray<T, detail::plusOne(NH)>;

  QpDims dims_{};
  QpSettings settings_{};
  QpInfo info_{};
  Solution sol_{};
  bool have_solution_ = false;
};

}  // namespace tubewalk::runtime
