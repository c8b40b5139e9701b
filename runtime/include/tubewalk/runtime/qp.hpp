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

#include <algorithm>
#include <array>
#include <cmath>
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
/// start/terminal polytopes; any of them may be Eigen::Dynamic. ExternalRows (docs/decisions.md
/// 107): H0, h0, Hf, hf are not stored here but point to caller-owned constant rows (row-major
/// n_start × n, resp. n_terminal × n, e.g. the exported tables in flash, runtime/onboard); the
/// start rows are read as start_sign · H0 (±1: the onboard step passes Z_x's rows and −1). The
/// pointed-to rows must stay valid and unchanged during QpSolver::solve.
template <class Scalar_, int NX, int NU, int NH, int NC0 = 40, int NCF = 64, bool ExternalRows = false>
struct StageQp {
  using Scalar = Scalar_;
  static constexpr int kNx = NX, kNu = NU, kNh = NH, kNc0 = NC0, kNcf = NCF;
  static constexpr bool kExternalRows = ExternalRows;
  using VecX = Eigen::Matrix<Scalar, NX, 1>;
  using VecU = Eigen::Matrix<Scalar, NU, 1>;
  using MatXX = Eigen::Matrix<Scalar, NX, NX>;
  using MatXU = Eigen::Matrix<Scalar, NX, NU>;
  using MatUU = Eigen::Matrix<Scalar, NU, NU>;
  using MatC0 = std::conditional_t<ExternalRows, const Scalar*, Eigen::Matrix<Scalar, NC0, NX>>;
  using VecC0 = std::conditional_t<ExternalRows, const Scalar*, Eigen::Matrix<Scalar, NC0, 1>>;
  using MatCf = std::conditional_t<ExternalRows, const Scalar*, Eigen::Matrix<Scalar, NCF, NX>>;
  using VecCf = std::conditional_t<ExternalRows, const Scalar*, Eigen::Matrix<Scalar, NCF, 1>>;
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
  Scalar start_sign = Scalar(1);  ///< ExternalRows only: the start rows are start_sign · H0 (±1)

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

/// When the solver refines an interior-point solution on its identified active set (see
/// qp_solver.hpp, "Polish"): kAuto does it for Scalar = float only.
enum class Polish : std::uint8_t { kAuto, kAlways, kNever };

/// Solver options; validate() returns the first violated rule or nullptr.
struct QpSettings {
  int max_iterations = 30;   ///< iteration budget per solve (≥ 1)
  /// KKT tolerance: ‖stationarity‖∞, ‖primal residual‖∞ and the gap sᵀλ. Scalar = float tests the
  /// stationarity relative to the magnitude of its terms (see qp_solver.hpp); use about 1e-4 there.
  double tolerance = 1e-6;
  double warm_margin = 1e-2; ///< warm start: slacks and multipliers are pushed to ≥ this value
  /// Try first the problem with only the x_0 constraints (exact Riccati value function plus a dense
  /// n-variable QP); keep it when every other constraint holds and the KKT test passes, else run
  /// the full interior point. Exact either way; a large saving when few bounds are active.
  bool screening = true;
  /// Active-set polish after the interior point. It costs one Riccati factorisation and at most
  /// polish_sweeps vector sweeps, and is kept only when the refined point passes the KKT test.
  Polish polish = Polish::kAuto;
  int polish_sweeps = 6;     ///< multiplier-update sweeps of the polish (≥ 1)
  [[nodiscard]] const char* validate() const noexcept {
    if (max_iterations < 1) return "max_iterations must be >= 1";
    if (!(tolerance > 0.0)) return "tolerance must be > 0";
    if (!(warm_margin > 0.0)) return "warm_margin must be > 0";
    if (polish_sweeps < 1) return "polish_sweeps must be >= 1";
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
  bool polished = false;       ///< the returned point is the active-set polish (QpSettings::polish)
};

// ---- implementation of the small members ---------------------------------------------------
namespace detail {
template <class Arr>
void resizeStages(Arr& a, int count) {
  if constexpr (requires { a.resize(std::size_t{}); }) a.resize(static_cast<std::size_t>(count));
}
}  // namespace detail

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
void StageQp<S, NX, NU, NH, NC0, NCF, EXT>::resize(const QpDims& d) {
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
  start_sign = S(1);
  if constexpr (EXT) {
    H0 = nullptr;
    h0 = nullptr;
  } else if constexpr (NC0 == Eigen::Dynamic) {
    H0.setZero(d.start_capacity, n);
    h0.setZero(d.start_capacity);
  } else {
    H0.setZero(NC0, n);
    h0.setZero();
  }
  e0.setZero(n);
  terminal = TerminalKind::kNone;
  n_terminal = 0;
  if constexpr (EXT) {
    Hf = nullptr;
    hf = nullptr;
  } else if constexpr (NCF == Eigen::Dynamic) {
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

// ---- general sparse form (docs/qp-format.md) -------------------------------------------------

/// One entry (row, col, value) of a sparse matrix in triplet form (0-based).
struct Triplet {
  int row = 0;
  int col = 0;
  double value = 0.0;
};

/// A StageQp written as a general sparse QP, for dumps and for other solvers (docs/qp-format.md):
/// ```
///   min ½ zᵀ H z + gᵀ z    s.t.  A_eq z = b_eq,   G z ≤ h,   lb ≤ z ≤ ub    (±∞ bounds allowed)
///   z = [x_0 … x_N | u_0 … u_{N−1} | t (soft terminal only)]
/// ```
/// H is stored as its lower triangle (row ≥ col). Equality rows: x_0 = x0_fixed (StartKind::kFixed
/// only), then the dynamics x_{i+1} − A_i x_i − B_i u_i = c_i, i = 0..N−1 (n rows each).
/// Inequality rows: the start polytope H0 x_0 ≤ h0 + H0 e0 (n_start rows, StartKind::kPolytope), the
/// terminal polytope Hf x_N ≤ hf, then for the soft terminal x_N − t ≤ 0 (n rows) and −x_N − t ≤ 0
/// (n rows). The x_0 bounds are infinite with StartKind::kFixed (the solver ignores them).
/// Built offline (allocates); not for the control loop.
struct SparseQp {
  int n = 0, m = 0, horizon = 0;  ///< stage sizes
  int n_vars = 0;                 ///< size of z
  std::vector<Triplet> H;         ///< lower triangle of the Hessian, n_vars × n_vars
  std::vector<double> g;          ///< linear cost, n_vars
  std::vector<double> lb, ub;     ///< variable bounds, n_vars (±infinity: none)
  int n_eq = 0;                   ///< equality rows
  std::vector<Triplet> A_eq;      ///< n_eq × n_vars
  std::vector<double> b_eq;       ///< n_eq
  int n_ineq = 0;                 ///< inequality rows
  std::vector<Triplet> G;         ///< n_ineq × n_vars
  std::vector<double> h;          ///< n_ineq
  /// Offsets of x_i, u_i and t in z.
  [[nodiscard]] int xOffset(int i) const noexcept { return i * n; }
  [[nodiscard]] int uOffset(int i) const noexcept { return n * (horizon + 1) + i * m; }
  [[nodiscard]] int tOffset() const noexcept { return n * (horizon + 1) + m * horizon; }
};

/// A primal-dual point of a SparseQp. Lagrangian ½zᵀHz + gᵀz + yᵀ(A_eq z − b_eq) + μᵀ(G z − h)
/// + λ_loᵀ(lb − z) + λ_hiᵀ(z − ub) with μ, λ_lo, λ_hi ≥ 0 (0 on infinite bounds), so that
/// stationarity reads H z + g + A_eqᵀ y + Gᵀ μ − λ_lo + λ_hi = 0.
struct SparsePoint {
  std::vector<double> z, y, mu, lam_lo, lam_hi;
};

/// Writes `qp` in the sparse form (always double).
template <class Qp>
[[nodiscard]] SparseQp toSparse(const Qp& qp) {
  SparseQp s;
  const int n = qp.dims.nx, m = qp.dims.nu, N = qp.dims.horizon;
  const bool fixed = qp.start == StartKind::kFixed;
  const bool soft = qp.terminal == TerminalKind::kSoftEquality;
  const int n_start = fixed ? 0 : qp.n_start;
  const int n_term = qp.terminal == TerminalKind::kPolytope ? qp.n_terminal : 0;
  s.n = n;
  s.m = m;
  s.horizon = N;
  s.n_vars = n * (N + 1) + m * N + (soft ? n : 0);
  const auto nv = static_cast<std::size_t>(s.n_vars);
  const double inf = std::numeric_limits<double>::infinity();
  s.g.assign(nv, 0.0);
  s.lb.assign(nv, -inf);
  s.ub.assign(nv, inf);
  auto d = [](auto v) { return static_cast<double>(v); };
  auto addBlock = [&](std::vector<Triplet>& t, int r0, int c0, const auto& M, double scale, bool lower) {
    for (int r = 0; r < M.rows(); ++r)
      for (int c = 0; c < (lower ? r + 1 : M.cols()); ++c)
        if (M(r, c) != 0) t.push_back({r0 + r, c0 + c, scale * d(M(r, c))});
  };
  // Objective (weights not halved in StageQp: H = 2L, 2R, 2P (+ zq), g = q, r, p (+ zl on t)).
  for (int i = 0; i < N; ++i) {
    addBlock(s.H, s.xOffset(i), s.xOffset(i), qp.L[i], 2.0, true);
    addBlock(s.H, s.uOffset(i), s.uOffset(i), qp.R[i], 2.0, true);
    for (int k = 0; k < n; ++k) s.g[static_cast<std::size_t>(s.xOffset(i) + k)] = d(qp.q[i](k));
    for (int k = 0; k < m; ++k) s.g[static_cast<std::size_t>(s.uOffset(i) + k)] = d(qp.r[i](k));
  }
  {
    Eigen::MatrixXd PN = 2.0 * qp.P.template cast<double>();
    if (soft) PN.diagonal() += qp.zq.template cast<double>();
    addBlock(s.H, s.xOffset(N), s.xOffset(N), PN, 1.0, true);
    for (int k = 0; k < n; ++k) s.g[static_cast<std::size_t>(s.xOffset(N) + k)] = d(qp.p(k));
    if (soft)
      for (int k = 0; k < n; ++k) s.g[static_cast<std::size_t>(s.tOffset() + k)] = d(qp.zl(k));
  }
  // Bounds.
  for (int i = 0; i <= N; ++i)
    for (int k = 0; k < n; ++k) {
      if (fixed && i == 0) continue;
      s.lb[static_cast<std::size_t>(s.xOffset(i) + k)] = d(qp.xlo[i](k));
      s.ub[static_cast<std::size_t>(s.xOffset(i) + k)] = d(qp.xhi[i](k));
    }
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < m; ++k) {
      s.lb[static_cast<std::size_t>(s.uOffset(i) + k)] = d(qp.ulo[i](k));
      s.ub[static_cast<std::size_t>(s.uOffset(i) + k)] = d(qp.uhi[i](k));
    }
  // Equality rows.
  int row = 0;
  if (fixed) {
    for (int k = 0; k < n; ++k, ++row) {
      s.A_eq.push_back({row, s.xOffset(0) + k, 1.0});
      s.b_eq.push_back(d(qp.x0_fixed(k)));
    }
  }
  for (int i = 0; i < N; ++i, row += n) {
    for (int k = 0; k < n; ++k) s.A_eq.push_back({row + k, s.xOffset(i + 1) + k, 1.0});
    addBlock(s.A_eq, row, s.xOffset(i), qp.A[i], -1.0, false);
    addBlock(s.A_eq, row, s.uOffset(i), qp.B[i], -1.0, false);
    for (int k = 0; k < n; ++k) s.b_eq.push_back(d(qp.c[i](k)));
  }
  s.n_eq = row;
  // Inequality rows.
  row = 0;
  for (int r = 0; r < n_start; ++r, ++row) {
    double rhs = d(qp.h0(r));
    for (int k = 0; k < n; ++k) {
      if (qp.H0(r, k) != 0) s.G.push_back({row, s.xOffset(0) + k, d(qp.H0(r, k))});
      rhs += d(qp.H0(r, k)) * d(qp.e0(k));
    }
    s.h.push_back(rhs);
  }
  for (int r = 0; r < n_term; ++r, ++row) {
    for (int k = 0; k < n; ++k)
      if (qp.Hf(r, k) != 0) s.G.push_back({row, s.xOffset(N) + k, d(qp.Hf(r, k))});
    s.h.push_back(d(qp.hf(r)));
  }
  if (soft) {
    for (double sign : {1.0, -1.0})
      for (int k = 0; k < n; ++k, ++row) {
        s.G.push_back({row, s.xOffset(N) + k, sign});
        s.G.push_back({row, s.tOffset() + k, -1.0});
        s.h.push_back(0.0);
      }
  }
  s.n_ineq = row;
  return s;
}

/// The solver's solution of `qp` as a primal-dual point of toSparse(qp) (multiplier signs as in
/// SparsePoint). With StartKind::kFixed the multiplier of x_0 = x0_fixed follows from stationarity
/// in x_0.
template <class Qp, class Solution>
[[nodiscard]] SparsePoint toSparsePoint(const Qp& qp, const Solution& sol) {
  const SparseQp s = toSparse(qp);
  const int n = qp.dims.nx, m = qp.dims.nu, N = qp.dims.horizon;
  const bool fixed = qp.start == StartKind::kFixed;
  const bool soft = qp.terminal == TerminalKind::kSoftEquality;
  const int n_start = fixed ? 0 : qp.n_start;
  const int n_term = qp.terminal == TerminalKind::kPolytope ? qp.n_terminal : 0;
  auto d = [](auto v) { return static_cast<double>(v); };
  SparsePoint p;
  const auto nv = static_cast<std::size_t>(s.n_vars);
  p.z.assign(nv, 0.0);
  p.lam_lo.assign(nv, 0.0);
  p.lam_hi.assign(nv, 0.0);
  auto at = [](std::vector<double>& v, int i) -> double& { return v[static_cast<std::size_t>(i)]; };
  for (int i = 0; i <= N; ++i)
    for (int k = 0; k < n; ++k) {
      at(p.z, s.xOffset(i) + k) = d(sol.x[i](k));
      if (fixed && i == 0) continue;
      at(p.lam_lo, s.xOffset(i) + k) = d(sol.lam_xlo[i](k));
      at(p.lam_hi, s.xOffset(i) + k) = d(sol.lam_xhi[i](k));
    }
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < m; ++k) {
      at(p.z, s.uOffset(i) + k) = d(sol.u[i](k));
      at(p.lam_lo, s.uOffset(i) + k) = d(sol.lam_ulo[i](k));
      at(p.lam_hi, s.uOffset(i) + k) = d(sol.lam_uhi[i](k));
    }
  if (soft)
    for (int k = 0; k < n; ++k) at(p.z, s.tOffset() + k) = d(sol.t(k));
  if (fixed) {
    // 2 L_0 x_0 + q_0 − A_0ᵀ ν_0 + y_0 = 0.
    const Eigen::VectorXd x0 = sol.x[0].template cast<double>();
    const Eigen::VectorXd y0 = -(2.0 * qp.L[0].template cast<double>() * x0 + qp.q[0].template cast<double>() -
                                 qp.A[0].template cast<double>().transpose() * sol.nu[0].template cast<double>());
    for (int k = 0; k < n; ++k) p.y.push_back(y0(k));
  }
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < n; ++k) p.y.push_back(d(sol.nu[i](k)));
  for (int r = 0; r < n_start; ++r) p.mu.push_back(d(sol.lam_start(r)));
  for (int r = 0; r < n_term; ++r) p.mu.push_back(d(sol.lam_terminal(r)));
  if (soft) {
    for (int k = 0; k < n; ++k) p.mu.push_back(d(sol.lam_soft_pos(k)));
    for (int k = 0; k < n; ++k) p.mu.push_back(d(sol.lam_soft_neg(k)));
  }
  return p;
}

/// KKT residuals of a SparsePoint, each an ∞-norm: stationarity, primal (equalities, inequality
/// and bound violations), dual sign, and complementarity max_j |λ_j · slack_j|.
struct SparseKkt {
  double stationarity = 0, primal = 0, dual_sign = 0, complementarity = 0;
  [[nodiscard]] double worst() const noexcept {
    return std::max(std::max(stationarity, primal), std::max(dual_sign, complementarity));
  }
};

/// Recomputes every KKT residual of (s, p) from the sparse data alone.
[[nodiscard]] inline SparseKkt checkSparseKkt(const SparseQp& s, const SparsePoint& p) {
  SparseKkt k;
  const auto nv = static_cast<std::size_t>(s.n_vars);
  std::vector<double> grad(s.g), az(static_cast<std::size_t>(s.n_eq), 0.0), gz(static_cast<std::size_t>(s.n_ineq), 0.0);
  for (const Triplet& t : s.H) {
    const auto r = static_cast<std::size_t>(t.row), c = static_cast<std::size_t>(t.col);
    grad[r] += t.value * p.z[c];
    if (r != c) grad[c] += t.value * p.z[r];
  }
  for (const Triplet& t : s.A_eq) {
    az[static_cast<std::size_t>(t.row)] += t.value * p.z[static_cast<std::size_t>(t.col)];
    grad[static_cast<std::size_t>(t.col)] += t.value * p.y[static_cast<std::size_t>(t.row)];
  }
  for (const Triplet& t : s.G) {
    gz[static_cast<std::size_t>(t.row)] += t.value * p.z[static_cast<std::size_t>(t.col)];
    grad[static_cast<std::size_t>(t.col)] += t.value * p.mu[static_cast<std::size_t>(t.row)];
  }
  auto upd = [](double& a, double b) { a = std::max(a, std::abs(b)); };
  for (std::size_t j = 0; j < nv; ++j) {
    upd(k.stationarity, grad[j] - p.lam_lo[j] + p.lam_hi[j]);
    for (int side = 0; side < 2; ++side) {
      const double bound = side == 0 ? s.lb[j] : s.ub[j];
      const double lam = side == 0 ? p.lam_lo[j] : p.lam_hi[j];
      if (!std::isfinite(bound)) {
        upd(k.complementarity, lam);
        continue;
      }
      const double slack = side == 0 ? p.z[j] - bound : bound - p.z[j];
      upd(k.primal, std::min(slack, 0.0));
      upd(k.dual_sign, std::min(lam, 0.0));
      upd(k.complementarity, lam * slack);
    }
  }
  for (std::size_t r = 0; r < az.size(); ++r) upd(k.primal, az[r] - s.b_eq[r]);
  for (std::size_t r = 0; r < gz.size(); ++r) {
    const double slack = s.h[r] - gz[r];
    upd(k.primal, std::min(slack, 0.0));
    upd(k.dual_sign, std::min(p.mu[r], 0.0));
    upd(k.complementarity, p.mu[r] * slack);
  }
  return k;
}

}  // namespace tubewalk::runtime
