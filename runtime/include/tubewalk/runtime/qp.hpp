#pragma once
/// @file qp.hpp
/// Data of the stage-structured LTV QP solved at every tube-MPC step (SPEC §6, problem (10)),
/// the solver status, settings and result summary. The solver itself is in qp_solver.hpp.
///
/// Problem (every matrix sized by the template dimensions, or by QpDims on the dynamic path):
/// ```
///  min  Σ_{i<N} ( x_iᵀ L_i x_i + u_iᵀ R_i u_i + q_iᵀ x_i + r_iᵀ u_i )  +  x_Nᵀ P x_N + pᵀ x_N
///       [ soft terminal:  + Σ_j zl_j |x_N,j| + ½ zq_j x_N,j² ]               (weights NOT halved)
///  s.t. x_{i+1} = A_i x_i + B_i u_i + c_i                                  i = 0..N−1
///       xlo_i ≤ x_i ≤ xhi_i  (i = 0..N),  ulo_i ≤ u_i ≤ uhi_i  (i = 0..N−1)   (±∞ allowed)
///       start:    x_0 = x0_fixed                          (StartKind::kFixed: x_0 bounds ignored)
///             or  H0 (x_0 − e0) ≤ h0,  n_start rows       (StartKind::kPolytope; 0 rows = free)
///       terminal: none | Hf x_N ≤ hf, n_terminal rows | soft equality x_N = 0 (ℓ₁ + ℓ₂ penalty)
/// ```
/// L_i, R_i, P must be symmetric; L_i, P positive semidefinite, R_i positive definite.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace tubewalk::runtime {

/// Result of a solve (STYLE.md memory contract).
enum class SolveStatus : std::uint8_t {
  kSolved,            ///< tolerances met
  kMaxIterations,     ///< budget hit; last iterate is usable (see isUsable)
  kInfeasible,        ///< certificate of primal infeasibility
  kNumericalFailure,  ///< NaN or factorisation breakdown; output untouched
  kInvalidInput,      ///< sizes or bounds inconsistent with the workspace
};

/// kSolved and kMaxIterations leave a solution the controller may apply.
[[nodiscard]] constexpr bool isUsable(SolveStatus s) noexcept {
  return s == SolveStatus::kSolved || s == SolveStatus::kMaxIterations;
}

/// Stable lower-case name ("solved", "max_iterations", "infeasible", "numerical_failure",
/// "invalid_input") used in logs and QP.json.
[[nodiscard]] constexpr const char* toString(SolveStatus s) noexcept {
  switch (s) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kMaxIterations: return "max_iterations";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kNumericalFailure: return "numerical_failure";
    case SolveStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

/// How x_0 is constrained.
enum class StartKind : std::uint8_t {
  kFixed,     ///< x_0 = x0_fixed
  kPolytope,  ///< H0 (x_0 − e0) ≤ h0 (tube start around the measured error e0), plus x_0 bounds
};

/// Terminal ingredient on x_N.
enum class TerminalKind : std::uint8_t {
  kNone,          ///< only the terminal penalty and the x_N bounds
  kPolytope,      ///< Hf x_N ≤ hf (hard)
  kSoftEquality,  ///< x_N = 0 relaxed with Σ zl_j |x_N,j| + ½ zq_j x_N,j²
};

/// Run-time sizes. On the fixed-size path they must equal the template arguments; the row
/// capacities bound n_start / n_terminal of every later problem.
struct QpDims {
  int nx = 0;                  ///< state dimension n
  int nu = 0;                  ///< input dimension m
  int horizon = 0;             ///< N_H ≥ 1
  int start_capacity = 0;      ///< max rows of H0 (≤ template NC0 when that is fixed)
  int terminal_capacity = 0;   ///< max rows of Hf (≤ template NCF when that is fixed)
};

namespace detail {
/// std::array for a fixed count, std::vector (sized at setup) for Eigen::Dynamic.
template <class T, int N>
using StageArray = std::conditional_t<N == Eigen::Dynamic, std::vector<T>, std::array<T, (N < 0 ? 0 : N)>>;
constexpr int plusOne(int n) { return n == Eigen::Dynamic ? Eigen::Dynamic : n + 1; }
}  // namespace detail

/// The QP of one step. Create once with `resize(dims)` (allocates on the dynamic path), then
/// overwrite the fields every step: nothing here allocates after resize.
/// Template: Scalar (float/double), NX = n, NU = m, NH = N_H, NC0/NCF = row capacities of the
/// start/terminal polytopes; any of them may be Eigen::Dynamic.
template <class Scalar_, int NX, int NU, int NH, int NC0 = 40, int NCF = 64>
struct StageQp {
  using Scalar = Scalar_;
  static constexpr int kNx = NX, kNu = NU, kNh = NH, kNc0 = NC0, kNcf = NCF;
  using VecX = Eigen::Matrix<Scalar, NX, 1>;
  using VecU = Eigen::Matrix<Scalar, NU, 1>;
  using MatXX = Eigen::Matrix<Scalar, NX, NX>;
  using MatXU = Eigen::Matrix<Scalar, NX, NU>;
  using MatUU = Eigen::Matrix<Scalar, NU, NU>;
  using MatC0 = Eigen::Matrix<Scalar, NC0, NX>;
  using VecC0 = Eigen::Matrix<Scalar, NC0, 1>;
  using MatCf = Eigen::Matrix<Scalar, NCF, NX>;
  using VecCf = Eigen::Matrix<Scalar, NCF, 1>;
  template <class T>
  using Stages = detail::StageArray<T, NH>;                     ///< N entries
  template <class T>
  using Nodes = detail::StageArray<T, detail::plusOne(NH)>;    ///< N + 1 entries

  QpDims dims;

  Stages<MatXX> A;   ///< A_i, n×n
  Stages<MatXU> B;   ///< B_i, n×m
  Stages<VecX> c;    ///< affine dynamics offset c_i, n (zero for the tube MPC error dynamics)
  Stages<MatXX> L;   ///< stage state weight L_i, n×n symmetric ⪰ 0
  Stages<MatUU> R;   ///< stage input weight R_i, m×m symmetric ≻ 0
  Stages<VecX> q;    ///< linear state cost q_i, n
  Stages<VecU> r;    ///< linear input cost r_i, m
  MatXX P;           ///< terminal penalty, n×n symmetric ⪰ 0
  VecX p;            ///< linear terminal cost, n

  Nodes<VecX> xlo, xhi;   ///< state bounds, i = 0..N (±infinity for none)
  Stages<VecU> ulo, uhi;  ///< input bounds, i = 0..N−1

  StartKind start = StartKind::kPolytope;
  VecX x0_fixed;      ///< x_0 for StartKind::kFixed
  int n_start = 0;    ///< rows of H0 in use (≤ dims.start_capacity)
  MatC0 H0;           ///< tube-start polytope rows (first n_start used), capacity×n
  VecC0 h0;           ///< right-hand side, capacity
  VecX e0;            ///< centre of the tube start (measured error), n

  TerminalKind terminal = TerminalKind::kNone;
  int n_terminal = 0;  ///< rows of Hf in use
  MatCf Hf;            ///< terminal polytope rows (first n_terminal used), capacity×n
  VecCf hf;            ///< right-hand side
  VecX zl;             ///< soft terminal ℓ₁ weights ≥ 0, n
  VecX zq;             ///< soft terminal ℓ₂ weights ≥ 0, n

  /// Sizes every member for `d` and fills a valid neutral problem (identity dynamics, identity
  /// weights, infinite bounds, free start, no terminal constraint). Allocates on dynamic paths.
  void resize(const QpDims& d);
};

/// Optimal (or last) point of a StageQp: primal x, u and the multipliers that certify it.
/// Sign convention of the Lagrangian: J + Σ ν_iᵀ(x_{i+1} − A_i x_i − B_i u_i − c_i) − Σ λ_j v_j(x, u)
/// where every inequality is written v_j ≥ 0 (x − xlo, xhi − x, u − ulo, uhi − u,
/// h0 − H0(x_0 − e0), hf − Hf x_N, t − x_N, t + x_N with t the ℓ₁ epigraph variable); λ ≥ 0.
/// Multipliers of infinite bounds are 0.
template <class Scalar_, int NX, int NU, int NH, int NC0 = 40, int NCF = 64>
struct StageQpSolution {
  using Scalar = Scalar_;
  using VecX = Eigen::Matrix<Scalar, NX, 1>;
  using VecU = Eigen::Matrix<Scalar, NU, 1>;
  using VecC0 = Eigen::Matrix<Scalar, NC0, 1>;
  using VecCf = Eigen::Matrix<Scalar, NCF, 1>;
  detail::StageArray<VecX, detail::plusOne(NH)> x;  ///< x_0..x_N
  detail::StageArray<VecU, NH> u;                   ///< u_0..u_{N−1}
  detail::StageArray<VecX, NH> nu;                  ///< dynamics multipliers ν_0..ν_{N−1}
  detail::StageArray<VecX, detail::plusOne(NH)> lam_xlo, lam_xhi;  ///< state-bound multipliers
  detail::StageArray<VecU, NH> lam_ulo, lam_uhi;                    ///< input-bound multipliers
  VecC0 lam_start;     ///< start polytope (first n_start entries)
  VecCf lam_terminal;  ///< terminal polytope (first n_terminal entries)
  VecX lam_soft_pos;   ///< soft terminal: multipliers of t − x_N ≥ 0
  VecX lam_soft_neg;   ///< soft terminal: multipliers of t + x_N ≥ 0
  VecX t;              ///< soft terminal: ℓ₁ epigraph variable t ≥ |x_N|
  void resize(const QpDims& d);
};

/// Solver options; validate() returns the first violated rule or nullptr.
struct QpSettings {
  int max_iterations = 30;   ///< iteration budget per solve (≥ 1)
  double tolerance = 1e-6;   ///< KKT tolerance: ‖stationarity‖∞, ‖primal residual‖∞ and the gap sᵀλ
  double warm_margin = 1e-2; ///< warm start: slacks and multipliers are pushed to ≥ this value
  /// Try first the problem with only the x_0 constraints (exact Riccati value function plus a dense
  /// n-variable QP); keep it when every other constraint holds and the KKT test passes, else run
  /// the full interior point. Exact either way; a large saving when few bounds are active.
  bool screening = true;
  [[nodiscard]] const char* validate() const noexcept {
    if (max_iterations < 1) return "max_iterations must be >= 1";
    if (!(tolerance > 0.0)) return "tolerance must be > 0";
    if (!(warm_margin > 0.0)) return "warm_margin must be > 0";
    return nullptr;
  }
};

/// How a solve is started.
enum class WarmStart : std::uint8_t {
  kCold,      ///< fixed heuristic start
  kShifted,   ///< previous solution shifted by one stage (the next MPC step)
  kPrevious,  ///< previous solution as is (same step, e.g. after data changed slightly)
};

/// Summary of the last solve.
struct QpInfo {
  SolveStatus status = SolveStatus::kInvalidInput;
  int iterations = 0;
  double objective = 0.0;      ///< J at the returned point (the convention of qp.hpp)
  double stationarity = 0.0;   ///< ‖∇ Lagrangian‖∞
  double primal = 0.0;         ///< ‖dynamics and inequality residual‖∞
  double complementarity = 0.0;///< duality gap sᵀλ = Σ_j s_j λ_j
  bool screened = false;       ///< solved by the screening phase (see QpSettings::screening)
};

// ---- implementation of the small members ---------------------------------------------------
namespace detail {
template <class Arr>
void resizeStages(Arr& a, int count) {
  if constexpr (requires { a.resize(std::size_t{}); }) a.resize(static_cast<std::size_t>(count));
}
}  // namespace detail

template <class S, int NX, int NU, int NH, int NC0, int NCF>
void StageQp<S, NX, NU, NH, NC0, NCF>::resize(const QpDims& d) {
  dims = d;
  const int n = d.nx, m = d.nu, N = d.horizon;
  detail::resizeStages(A, N);
  detail::resizeStages(B, N);
  detail::resizeStages(c, N);
  detail::resizeStages(L, N);
  detail::resizeStages(R, N);
  detail::resizeStages(q, N);
  detail::resizeStages(r, N);
  detail::resizeStages(xlo, N + 1);
  detail::resizeStages(xhi, N + 1);
  detail::resizeStages(ulo, N);
  detail::resizeStages(uhi, N);
  const S inf = std::numeric_limits<S>::infinity();
  for (int i = 0; i < N; ++i) {
    A[i].setIdentity(n, n);
    B[i].setZero(n, m);
    c[i].setZero(n);
    L[i].setIdentity(n, n);
    R[i].setIdentity(m, m);
    q[i].setZero(n);
    r[i].setZero(m);
    ulo[i].setConstant(m, -inf);
    uhi[i].setConstant(m, inf);
  }
  for (int i = 0; i <= N; ++i) {
    xlo[i].setConstant(n, -inf);
    xhi[i].setConstant(n, inf);
  }
  P.setIdentity(n, n);
  p.setZero(n);
  start = StartKind::kPolytope;
  x0_fixed.setZero(n);
  n_start = 0;
  if constexpr (NC0 == Eigen::Dynamic) {
    H0.setZero(d.start_capacity, n);
    h0.setZero(d.start_capacity);
  } else {
    H0.setZero(NC0, n);
    h0.setZero();
  }
  e0.setZero(n);
  terminal = TerminalKind::kNone;
  n_terminal = 0;
  if constexpr (NCF == Eigen::Dynamic) {
    Hf.setZero(d.terminal_capacity, n);
    hf.setZero(d.terminal_capacity);
  } else {
    Hf.setZero(NCF, n);
    hf.setZero();
  }
  zl.setZero(n);
  zq.setZero(n);
}

template <class S, int NX, int NU, int NH, int NC0, int NCF>
void StageQpSolution<S, NX, NU, NH, NC0, NCF>::resize(const QpDims& d) {
  const int N = d.horizon;
  detail::resizeStages(x, N + 1);
  detail::resizeStages(u, N);
  detail::resizeStages(nu, N);
  detail::resizeStages(lam_xlo, N + 1);
  detail::resizeStages(lam_xhi, N + 1);
  detail::resizeStages(lam_ulo, N);
  detail::resizeStages(lam_uhi, N);
  for (auto& v : x) v.setZero(d.nx);
  for (auto& v : nu) v.setZero(d.nx);
  for (auto& v : lam_xlo) v.setZero(d.nx);
  for (auto& v : lam_xhi) v.setZero(d.nx);
  for (auto& v : u) v.setZero(d.nu);
  for (auto& v : lam_ulo) v.setZero(d.nu);
  for (auto& v : lam_uhi) v.setZero(d.nu);
  if constexpr (NC0 == Eigen::Dynamic) lam_start.setZero(d.start_capacity); else lam_start.setZero();
  if constexpr (NCF == Eigen::Dynamic) lam_terminal.setZero(d.terminal_capacity); else lam_terminal.setZero();
  lam_soft_pos.setZero(d.nx);
  lam_soft_neg.setZero(d.nx);
  t.setZero(d.nx);
}

}  // namespace tubewalk::runtime
