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
///
/// Single precision (Scalar = float, docs/decisions.md): the Riccati recursion uses the Joseph
/// form (sum of semidefinite terms), a factorisation breakdown is retried once with a small
/// proximal weight, and the stationarity test is relative to the magnitude of its terms
/// (‖∇L‖∞ ≤ tol · max(1, ‖∇J‖∞, ‖λ‖∞ max|H|, ‖ν‖∞ max|A, B|)); the primal and gap tests stay
/// absolute. Double precision is unchanged by all three.
///
/// Polish (QpSettings::polish; by default for float only): the interior point stops at a gap
/// sᵀλ ≈ tol, which leaves weakly active rows off by up to O(√gap). The polish takes the rows
/// with λ_j > s_j as the active set A, drops the others (λ = 0) and solves the equality-constrained
/// problem on A by the method of multipliers with a proximal term: one Riccati factorisation with
/// the weights ρ on A (0 elsewhere) and δ on every variable, then sweeps
///   z⁺ = argmin J(z) + δ/2‖z − z_k‖² + ρ/2 Σ_A v_j(z)² − λ_kᵀ v_A(z) (dynamics exact),
///   λ_A⁺ = λ_A − ρ v_A(z⁺),
/// each one backward and one forward vector sweep on the same factorisation. Its fixed point is
/// the exact KKT point of the active set. The result replaces the interior-point iterate only
/// when it passes the same KKT test (every row feasible, λ ≥ 0); otherwise the iterate is kept.
/// Everything is sized at setup(); solve() is noexcept and never allocates.
#include <tubewalk/runtime/qp.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tubewalk::runtime {

namespace detail {
/// In-place lower Cholesky factor of a small SPD matrix (upper triangle ignored); the diagonal
/// holds 1/L_jj so that solves need no division. Returns false when not positive definite.
template <class M>
[[nodiscard]] bool smallCholesky(M& a) noexcept {
  using S = typename M::Scalar;
  const Eigen::Index n = a.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    S d = a(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > S(0))) return false;
    const S inv = S(1) / std::sqrt(d);
    a(j, j) = inv;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      S v = a(i, j);
      for (Eigen::Index k = 0; k < j; ++k) v -= a(i, k) * a(j, k);
      a(i, j) = v * inv;
    }
  }
  return true;
}
/// Solves (L Lᵀ) X = B in place for the factor of smallCholesky; B may have several columns.
template <class M, class B>
void smallCholeskySolve(const M& l, B& b) noexcept {
  using S = typename M::Scalar;
  const Eigen::Index n = l.rows();
  for (Eigen::Index c = 0; c < b.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) {
      S v = b(i, c);
      for (Eigen::Index k = 0; k < i; ++k) v -= l(i, k) * b(k, c);
      b(i, c) = v * l(i, i);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      S v = b(i, c);
      for (Eigen::Index k = i + 1; k < n; ++k) v -= l(k, i) * b(k, c);
      b(i, c) = v * l(i, i);
    }
  }
}
/// v ← L⁻¹ v for the factor of smallCholesky.
template <class M, class V>
void smallForward(const M& l, V& b) noexcept {
  using S = typename M::Scalar;
  for (Eigen::Index i = 0; i < l.rows(); ++i) {
    S v = b(i);
    for (Eigen::Index k = 0; k < i; ++k) v -= l(i, k) * b(k);
    b(i) = v * l(i, i);
  }
}
/// v ← L⁻ᵀ v for the factor of smallCholesky.
template <class M, class V>
void smallBackward(const M& l, V& b) noexcept {
  using S = typename M::Scalar;
  for (Eigen::Index i = l.rows() - 1; i >= 0; --i) {
    S v = b(i);
    for (Eigen::Index k = i + 1; k < l.rows(); ++k) v -= l(k, i) * b(k);
    b(i) = v * l(i, i);
  }
}
/// Gᵀ-layout forward solve: out (n×m) = (L⁻¹ g)ᵀ for g (m×n) and the factor of smallCholesky.
template <class M, class G, class O>
void smallForwardSolveT(const M& l, const G& g, O& out) noexcept {
  using S = typename M::Scalar;
  const Eigen::Index m = l.rows();
  for (Eigen::Index i = 0; i < m; ++i) {
    out.col(i) = g.row(i).transpose();
    for (Eigen::Index k = 0; k < i; ++k) out.col(i) -= l(i, k) * out.col(k);
    out.col(i) *= l(i, i);
  }
  (void)sizeof(S);
}
/// K (m×n) = −(L⁻ᵀ Ĝ) for ĜT (n×m) from smallForwardSolveT.
template <class M, class G, class K>
void smallBackwardSolveT(const M& l, const G& gt, K& k) noexcept {
  const Eigen::Index m = l.rows();
  for (Eigen::Index i = m - 1; i >= 0; --i) {
    k.row(i) = -gt.col(i).transpose();
    for (Eigen::Index j = i + 1; j < m; ++j) k.row(i) -= l(j, i) * k.row(j);
    k.row(i) *= l(i, i);
  }
}
}  // namespace detail

/// Solver for StageQp<Scalar, NX, NU, NH, NC0, NCF>. Model/data split: setup() sizes the
/// workspace (may allocate), solve() only writes into it.
/// ExternalRows: the problem's polytope rows are caller-owned constant tables (StageQp, decision
/// 107); the solver never copies them (it reads every row from the problem in every pass).
template <class Scalar_, int NX, int NU, int NH, int NC0 = 40, int NCF = 64, bool ExternalRows = false>
class QpSolver {
 public:
  using Scalar = Scalar_;
  using Problem = StageQp<Scalar, NX, NU, NH, NC0, NCF, ExternalRows>;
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
  using Index = Eigen::Index;
  static constexpr bool kAllFixed = NX != Eigen::Dynamic && NU != Eigen::Dynamic && NH != Eigen::Dynamic &&
                                    NC0 != Eigen::Dynamic && NCF != Eigen::Dynamic;
  static constexpr bool kStageFixed = NX != Eigen::Dynamic && NU != Eigen::Dynamic && NH != Eigen::Dynamic;
  /// Inequality rows: [x ≥ xlo (all nodes) | x ≤ xhi | u ≥ ulo | u ≤ uhi | t − x_N ≥ 0 | t + x_N ≥ 0 |
  /// start rows | terminal rows]; the polytope rows in use follow the fixed part contiguously.
  static constexpr int kM = kAllFixed ? 2 * NX * (NH + 1) + 2 * NU * NH + 2 * NX + NC0 + NCF : Eigen::Dynamic;
  static constexpr int kZx = kStageFixed ? NX * (NH + 1) : Eigen::Dynamic;
  static constexpr int kZu = kStageFixed ? NU * NH : Eigen::Dynamic;
  static constexpr int kZn = kStageFixed ? NX * NH : Eigen::Dynamic;

  using VecX = Eigen::Matrix<Scalar, NX, 1>;
  using VecU = Eigen::Matrix<Scalar, NU, 1>;
  using MatXX = Eigen::Matrix<Scalar, NX, NX>;
  using MatXU = Eigen::Matrix<Scalar, NX, NU>;
  using MatUX = Eigen::Matrix<Scalar, NU, NX>;
  using MatUU = Eigen::Matrix<Scalar, NU, NU>;
  using VecM = Eigen::Matrix<Scalar, kM, 1>;
  using VecZx = Eigen::Matrix<Scalar, kZx, 1>;
  using VecZu = Eigen::Matrix<Scalar, kZu, 1>;
  using VecZn = Eigen::Matrix<Scalar, kZn, 1>;
  template <class T>
  using Stages = detail::StageArray<T, NH>;
  template <class T>
  using Nodes = detail::StageArray<T, detail::plusOne(NH)>;

  // Segment helpers: fixed-size views on the fixed path.
  template <class V>
  auto segX(V& v, Index off) const { return v.template segment<NX>(off, dims_.nx); }
  template <class V>
  auto segU(V& v, Index off) const { return v.template segment<NU>(off, dims_.nu); }
  template <class V>
  auto xs(V& v, int i) const { return v.template segment<NX>(Index{i} * dims_.nx, dims_.nx); }
  template <class V>
  auto us(V& v, int i) const { return v.template segment<NU>(Index{i} * dims_.nu, dims_.nu); }
  // Polytope rows of the problem as n-vectors (the start row without its sign s0_) and their
  // right-hand sides: read in place, from the problem's matrices or its external tables.
  auto startRow(const Problem& qp, int r) const noexcept {
    if constexpr (ExternalRows)
      return Eigen::Map<const VecX>(qp.H0 + Index{r} * dims_.nx, dims_.nx);
    else
      return qp.H0.row(r).transpose();
  }
  auto termRow(const Problem& qp, int r) const noexcept {
    if constexpr (ExternalRows)
      return Eigen::Map<const VecX>(qp.Hf + Index{r} * dims_.nx, dims_.nx);
    else
      return qp.Hf.row(r).transpose();
  }
  static Scalar startRhs(const Problem& qp, int r) noexcept {
    if constexpr (ExternalRows) return qp.h0[r]; else return qp.h0(r);
  }
  static Scalar termRhs(const Problem& qp, int r) noexcept {
    if constexpr (ExternalRows) return qp.hf[r]; else return qp.hf(r);
  }
  /// Sum and largest magnitude of the first `rows` rows of a polytope matrix (finiteness check,
  /// float stationarity scale).
  template <class M>
  void rowsSumMax(const M& H, int rows, Scalar& sum, Scalar& amax) const noexcept {
    sum = amax = Scalar(0);
    if (rows <= 0) return;
    if constexpr (ExternalRows) {
      const Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> flat(H, Index{rows} * dims_.nx);
      sum = flat.sum();
      amax = flat.cwiseAbs().maxCoeff();
    } else {
      sum = H.topRows(rows).sum();
      amax = H.topRows(rows).cwiseAbs().maxCoeff();
    }
  }
  template <class V>
  Scalar rhsSum(const V& h, int rows) const noexcept {
    if (rows <= 0) return Scalar(0);
    if constexpr (ExternalRows)
      return Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>(h, rows).sum();
    else
      return h.head(rows).sum();
  }

  [[nodiscard]] bool loadProblem(const Problem& qp) noexcept;
  void initialPoint(const Problem& qp, WarmStart warm) noexcept;
  void computeConstraintValues(const Problem& qp, VecM& V) noexcept;
  /// Residuals at the current iterate; returns false on NaN.
  bool residuals(const Problem& qp) noexcept;
  /// Weights of the inequality rows in the step Hessian: λ/s (interior point), none
  /// (screening), or W_ as set by the caller (polish).
  enum class Weights : std::uint8_t { kBarrier, kNone, kGiven };
  [[nodiscard]] bool factorize(const Problem& qp, Weights weights = Weights::kBarrier) noexcept;
  /// Active-set polish of the current interior-point iterate (see the file comment); true when
  /// the polished point passed the KKT test and replaced the iterate.
  [[nodiscard]] bool polish(const Problem& qp) noexcept;
  [[nodiscard]] bool polishEnabled() const noexcept {
    return settings_.polish == Polish::kAlways || (settings_.polish == Polish::kAuto && std::is_same_v<Scalar, float>);
  }
  void solveDirection(const Problem& qp) noexcept {
    backwardSweep(qp);
    forwardSweep(qp, nullptr);
  }
  void backwardSweep(const Problem& qp) noexcept;
  void forwardSweep(const Problem& qp, const VecX* x0) noexcept;
  /// Screening phase: solve with only the x_0 constraints (exact Riccati value function + a dense
  /// n-variable QP), accept if every other constraint holds and the KKT test passes.
  [[nodiscard]] bool screen(const Problem& qp) noexcept;
  [[nodiscard]] bool denseStartQp(const Problem& qp) noexcept;
  [[nodiscard]] bool activeSetStartQp(const Problem& qp, Index mc, bool use_hint) noexcept;
  [[nodiscard]] Scalar slackDirection(const Problem& qp) noexcept;
  [[nodiscard]] bool infeasibilityCertificate(const Problem& qp) noexcept;
  [[nodiscard]] double objective(const Problem& qp) noexcept;
  void storeSolution() noexcept;

  QpDims dims_{};
  QpSettings settings_{};
  QpInfo info_{};
  Solution sol_{};
  bool have_solution_ = false;

  // Sizes of the current problem.
  Index nx_all_ = 0, nu_all_ = 0, m_box_ = 0, m_fixed_ = 0, m_used_ = 0, off_c0_ = 0, off_cf_ = 0;
  int n_c0_ = 0, n_cf_ = 0;
  bool fixed_start_ = false, soft_ = false;
  Scalar m_active_ = 0;  // number of rows with mask 1

  // Iterate and directions.
  VecZx X_, dX_, gJX_, gX_, WX_;
  VecZu U_, dU_, gJU_, gU_, WU_;
  VecZn Nu_, NuP_, rp_;
  VecX T_, dT_, htt_, hxt_, gt_, statT_;
  VecM S_, L_, R_, dS_, dL_, W_, Y_, B0_, V_;
  // 0/1 per inequality row as bytes (decision 107): Mask_ = the row is in use, Act_ = the polish's
  // active set; mask()/act() give them as Scalar arrays, 1 − mask() is the former InvMask.
  using VecMb = Eigen::Matrix<std::uint8_t, kM, 1>;
  VecMb Mask_, Act_;
  auto mask() const noexcept { return Mask_.head(m_used_).template cast<Scalar>().array(); }
  auto invMask() const noexcept { return Scalar(1) - Mask_.head(m_used_).template cast<Scalar>().array(); }
  auto act() const noexcept { return Act_.head(m_used_).template cast<Scalar>().array(); }
  // Polish: active-row indicator and a copy of the interior-point iterate.
  VecM Lb_;  // S_ is kept in dS_ (the polish changes S_ only in its last step, decision 107)
  VecZx Xb_;
  VecZu Ub_;
  VecZn Nub_;
  VecX Tb_;
  Scalar s0_ = 1;  ///< sign of the start rows (StageQp::start_sign on external rows, else 1)

  // Riccati factorisation.
  Nodes<MatXX> Pm_;
  Nodes<VecX> pv_;
  Stages<MatUX> K_, Ge_;
  Stages<VecU> kv_;
  Stages<MatUU> llt_;  // Cholesky factors of R_i + B_iᵀ P_{i+1} B_i (smallCholesky layout)
  MatXX llt0_;         // Cholesky factor of P_0
  MatXX PA_, Qs_;
  MatXU PB_, GhT_;
  MatUU Re_;
  VecX tx_, gx_, dx0_;
  VecU gu_;
  VecZx statX_;
  VecZu statU_;
  static constexpr int kCs = (NX != Eigen::Dynamic && NC0 != Eigen::Dynamic) ? NC0 + 2 * NX : Eigen::Dynamic;
  // Dense start QP (screening) on the rows smap_(r) of the full row space (start rows, finite x_0
  // bounds): row r is b_r − a_rᵀx ≥ 0 with b_r = B0_(smap_(r)) and a_r read from the problem
  // (asCol/asDot); its vectors live in interior-point row vectors that are dead while it runs
  // (decision 107): λ in dS_ (read by screen() at its end), the temporaries in dL_, Lb_, W_, Y_,
  // R_, V_ and S_ (every one is rewritten before its next use by the interior point or the polish).
  Index cs_ = 0;
  auto csv(VecM& v) noexcept { return v.template segment<kCs>(0, cs_); }
  auto ls() noexcept { return csv(dS_); }
  auto ss() noexcept { return csv(dL_); }
  auto rs() noexcept { return csv(Lb_); }
  auto ws() noexcept { return csv(W_); }
  auto ys() noexcept { return csv(Y_); }
  auto dss() noexcept { return csv(R_); }
  auto dls() noexcept { return csv(V_); }
  auto ads() noexcept { return csv(S_); }
  [[nodiscard]] Scalar bs(Index r) const noexcept { return B0_(smap_(r)); }
  /// a_r of the dense start QP (a start row times s0_, or ∓e_k for the bounds of x_0), in acol_
  /// (sized at setup: no allocation on the dynamic path); valid until the next call.
  const VecX& asCol(const Problem& qp, Index r) noexcept {
    const Index row = smap_(r);
    if (row >= off_c0_) {
      acol_ = s0_ * startRow(qp, static_cast<int>(row - off_c0_));
    } else {
      acol_.setZero();
      if (row >= nx_all_) acol_(row - nx_all_) = Scalar(1); else acol_(row) = Scalar(-1);
    }
    return acol_;
  }
  VecX acol_;
  /// a_rᵀv (exactly the dot product with the stored row of the former copy).
  template <class V>
  [[nodiscard]] Scalar asDot(const Problem& qp, Index r, const V& v) const noexcept {
    const Index row = smap_(r);
    if (row >= off_c0_) return s0_ * startRow(qp, static_cast<int>(row - off_c0_)).dot(v);
    return row >= nx_all_ ? v(row - nx_all_) : -v(row);
  }
  Eigen::Matrix<Index, kCs, 1> smap_;
  VecX x0s_, dxs_, rds_, xu_, lamw_;
  VecX x0_hint_;  ///< screening: x_0 before the sweep (sized at setup)
  MatXX AhT_, schur_;
  detail::StageArray<Index, NX> wset_;
  bool warm_hint_ = false;
  Index mc_ = 0;
  int screen_iterations_ = 0;
  Scalar mu_ = 0, sigma_mu_ = 0;
  double res_stat_ = 0, res_prim_ = 0, res_comp_ = 0;
  // Float only: stationarity is tested against tol · stat_scale_ (magnitude of its terms, from
  // the gradients, multipliers and the data scales hmax_ = max|H0, Hf|, abmax_ = max|A, B|).
  double stat_scale_ = 1, hmax_ = 1, abmax_ = 1;
  Scalar reg_ = 0;  ///< float only: proximal weight of a regularised factorisation (0: none)
};

// =============================================================================================
// Implementation
// =============================================================================================

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
void QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::setup(const QpDims& d, const QpSettings& settings) {
// Freestanding builds (-fno-exceptions, no heap: firmware/, docs/decisions.md 86) cannot throw or
// build message strings; a violated setup rule there is a programming error and traps.
#if defined(__cpp_exceptions)
#define TUBEWALK_QP_SETUP_FAIL(message) throw std::invalid_argument(std::string("QpSolver::setup: ") + (message))
#else
#define TUBEWALK_QP_SETUP_FAIL(message) __builtin_trap()
#endif
  if (const char* rule = settings.validate()) TUBEWALK_QP_SETUP_FAIL(rule);
  if (d.nx < 1 || d.nu < 1 || d.horizon < 1) TUBEWALK_QP_SETUP_FAIL("nx, nu and horizon must be >= 1");
  if (d.start_capacity < 0 || d.terminal_capacity < 0) TUBEWALK_QP_SETUP_FAIL("capacities must be >= 0");
  if (NX != Eigen::Dynamic && d.nx != NX)
    TUBEWALK_QP_SETUP_FAIL("nx = " + std::to_string(d.nx) + " but the template fixes " + std::to_string(NX));
  if (NU != Eigen::Dynamic && d.nu != NU)
    TUBEWALK_QP_SETUP_FAIL("nu = " + std::to_string(d.nu) + " but the template fixes " + std::to_string(NU));
  if (NH != Eigen::Dynamic && d.horizon != NH)
    TUBEWALK_QP_SETUP_FAIL("horizon = " + std::to_string(d.horizon) + " but the template fixes " + std::to_string(NH));
  if (NC0 != Eigen::Dynamic && d.start_capacity > NC0) TUBEWALK_QP_SETUP_FAIL("start_capacity exceeds the template capacity");
  if (NCF != Eigen::Dynamic && d.terminal_capacity > NCF)
    TUBEWALK_QP_SETUP_FAIL("terminal_capacity exceeds the template capacity");
#undef TUBEWALK_QP_SETUP_FAIL
  dims_ = d;
  if constexpr (NC0 != Eigen::Dynamic) dims_.start_capacity = NC0;
  if constexpr (NCF != Eigen::Dynamic) dims_.terminal_capacity = NCF;
  settings_ = settings;
  const Index n = d.nx, m = d.nu, N = d.horizon;
  nx_all_ = n * (N + 1);
  nu_all_ = m * N;
  m_box_ = 2 * nx_all_ + 2 * nu_all_;
  m_fixed_ = m_box_ + 2 * n;
  const Index mcap = m_fixed_ + dims_.start_capacity + dims_.terminal_capacity;
  for (VecZx* v : {&X_, &dX_, &gJX_, &gX_, &WX_, &statX_, &Xb_}) v->setZero(nx_all_);
  for (VecZu* v : {&U_, &dU_, &gJU_, &gU_, &WU_, &statU_, &Ub_}) v->setZero(nu_all_);
  for (VecZn* v : {&Nu_, &NuP_, &rp_, &Nub_}) v->setZero(n * N);
  for (VecX* v : {&T_, &dT_, &htt_, &hxt_, &gt_, &statT_, &tx_, &gx_, &dx0_, &Tb_}) v->setZero(n);
  gu_.setZero(m);
  for (VecM* v : {&S_, &L_, &R_, &dS_, &dL_, &W_, &Y_, &B0_, &V_, &Lb_}) v->setZero(mcap);
  Mask_.setZero(mcap);
  Act_.setZero(mcap);
  detail::resizeStages(Pm_, static_cast<int>(N + 1));
  detail::resizeStages(pv_, static_cast<int>(N + 1));
  detail::resizeStages(K_, static_cast<int>(N));
  detail::resizeStages(Ge_, static_cast<int>(N));
  detail::resizeStages(kv_, static_cast<int>(N));
  detail::resizeStages(llt_, static_cast<int>(N));
  for (auto& P : Pm_) P.setZero(n, n);
  for (auto& p : pv_) p.setZero(n);
  for (auto& K : K_) K.setZero(m, n);
  for (auto& G : Ge_) G.setZero(m, n);
  for (auto& k : kv_) k.setZero(m);
  for (auto& f : llt_) f.setZero(m, m);
  llt0_.setZero(n, n);
  PA_.setZero(n, n);
  Qs_.setZero(n, n);
  PB_.setZero(n, m);
  GhT_.setZero(n, m);
  Re_.setZero(m, m);
  const Index cs = dims_.start_capacity + 2 * n;
  cs_ = cs;
  smap_.setZero(cs);
  acol_.setZero(n);
  x0s_.setZero(n);
  x0_hint_.setZero(n);
  xu_.setZero(n);
  lamw_.setZero(n);
  AhT_.setZero(n, n);
  schur_.setZero(n, n);
  detail::resizeStages(wset_, static_cast<int>(n));
  dxs_.setZero(n);
  rds_.setZero(n);
  sol_.resize(dims_);
  have_solution_ = false;
  info_ = QpInfo{};
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::loadProblem(const Problem& qp) noexcept {
  const QpDims& d = qp.dims;
  if (d.nx != dims_.nx || d.nu != dims_.nu || d.horizon != dims_.horizon) return false;
  const int n = dims_.nx, m = dims_.nu, N = dims_.horizon;
  fixed_start_ = qp.start == StartKind::kFixed;
  soft_ = qp.terminal == TerminalKind::kSoftEquality;
  n_c0_ = fixed_start_ ? 0 : qp.n_start;
  n_cf_ = qp.terminal == TerminalKind::kPolytope ? qp.n_terminal : 0;
  if (n_c0_ < 0 || n_c0_ > dims_.start_capacity || n_cf_ < 0 || n_cf_ > dims_.terminal_capacity) return false;
  if (qp.start != StartKind::kFixed && qp.start != StartKind::kPolytope) return false;
  if (qp.terminal != TerminalKind::kNone && qp.terminal != TerminalKind::kPolytope && !soft_) return false;
  // Sizes of the containers (dynamic path: the caller may have resized them differently).
  if (static_cast<int>(qp.A.size()) != N || static_cast<int>(qp.xlo.size()) != N + 1) return false;
  if constexpr (EXT) {
    if ((n_c0_ > 0 && (qp.H0 == nullptr || qp.h0 == nullptr)) || (n_cf_ > 0 && (qp.Hf == nullptr || qp.hf == nullptr)))
      return false;
    if (!(qp.start_sign == S(1) || qp.start_sign == S(-1))) return false;
    s0_ = qp.start_sign;
  } else {
    if (qp.H0.rows() < n_c0_ || qp.h0.size() < n_c0_ || qp.Hf.rows() < n_cf_ || qp.hf.size() < n_cf_) return false;
    s0_ = S(1);
  }
  off_c0_ = m_fixed_;
  off_cf_ = m_fixed_ + n_c0_;
  m_used_ = off_cf_ + n_cf_;

  // Data must be finite (sum trick: one NaN/Inf makes the sum non-finite).
  S acc = qp.P.sum() + qp.p.sum();
  for (int i = 0; i < N; ++i) {
    if (qp.A[i].rows() != n || qp.A[i].cols() != n || qp.B[i].rows() != n || qp.B[i].cols() != m) return false;
    acc += qp.A[i].sum() + qp.B[i].sum() + qp.c[i].sum() + qp.L[i].sum() + qp.R[i].sum() + qp.q[i].sum() + qp.r[i].sum();
  }
  if (fixed_start_) acc += qp.x0_fixed.sum();
  S sum0, max0, sumf, maxf;
  rowsSumMax(qp.H0, n_c0_, sum0, max0);
  rowsSumMax(qp.Hf, n_cf_, sumf, maxf);
  if (n_c0_ > 0) acc += sum0 + rhsSum(qp.h0, n_c0_) + qp.e0.sum();
  if (n_cf_ > 0) acc += sumf + rhsSum(qp.hf, n_cf_);
  if (soft_) {
    acc += qp.zl.sum() + qp.zq.sum();
    if ((qp.zl.array() < S(0)).any() || (qp.zq.array() < S(0)).any()) return false;
  }
  if (!std::isfinite(acc)) return false;
  if constexpr (std::is_same_v<S, float>) {
    double ab = 1, hm = 1;
    for (int i = 0; i < N; ++i)
      ab = std::max({ab, static_cast<double>(qp.A[i].cwiseAbs().maxCoeff()), static_cast<double>(qp.B[i].cwiseAbs().maxCoeff())});
    if (n_c0_ > 0) hm = std::max(hm, static_cast<double>(max0));
    if (n_cf_ > 0) hm = std::max(hm, static_cast<double>(maxf));
    abmax_ = ab;
    hmax_ = hm;
  }

  // Bounds: mask and sanitised constant terms (v = Sig x + B0 ≥ 0).
  const S inf = std::numeric_limits<S>::infinity();
  for (int i = 0; i <= N; ++i) {
    const auto& lo = qp.xlo[i];
    const auto& hi = qp.xhi[i];
    for (int k = 0; k < n; ++k) {
      const S a = lo(k), b = hi(k);
      if (!(a <= b) || a == inf || b == -inf) return false;  // also catches NaN
      const Index rl = Index{i} * n + k, ru = nx_all_ + rl;
      const bool use = !(fixed_start_ && i == 0);
      Mask_(rl) = (use && a > -inf) ? 1 : 0;
      Mask_(ru) = (use && b < inf) ? 1 : 0;
      B0_(rl) = Mask_(rl) != 0 ? -a : S(0);
      B0_(ru) = Mask_(ru) != 0 ? b : S(0);
    }
  }
  for (int i = 0; i < N; ++i) {
    const auto& lo = qp.ulo[i];
    const auto& hi = qp.uhi[i];
    for (int k = 0; k < m; ++k) {
      const S a = lo(k), b = hi(k);
      if (!(a <= b) || a == inf || b == -inf) return false;
      const Index rl = 2 * nx_all_ + Index{i} * m + k, ru = rl + nu_all_;
      Mask_(rl) = a > -inf ? 1 : 0;
      Mask_(ru) = b < inf ? 1 : 0;
      B0_(rl) = Mask_(rl) != 0 ? -a : S(0);
      B0_(ru) = Mask_(ru) != 0 ? b : S(0);
    }
  }
  Mask_.segment(m_box_, 2 * n).setConstant(soft_ ? 1 : 0);
  B0_.segment(m_box_, 2 * n).setZero();
  for (int r = 0; r < n_c0_; ++r) {
    B0_(off_c0_ + r) = startRhs(qp, r) + s0_ * startRow(qp, r).dot(qp.e0);
  }
  for (int r = 0; r < n_cf_; ++r) {
    B0_(off_cf_ + r) = termRhs(qp, r);
  }
  Mask_.segment(m_fixed_, n_c0_ + n_cf_).setOnes();
  m_active_ = mask().sum();
  return true;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
void QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::computeConstraintValues(const Problem& qp, VecM& V) noexcept {
  const Index n = dims_.nx;
  V.segment(0, nx_all_) = X_ + B0_.segment(0, nx_all_);
  V.segment(nx_all_, nx_all_) = B0_.segment(nx_all_, nx_all_) - X_;
  V.segment(2 * nx_all_, nu_all_) = U_ + B0_.segment(2 * nx_all_, nu_all_);
  V.segment(2 * nx_all_ + nu_all_, nu_all_) = B0_.segment(2 * nx_all_ + nu_all_, nu_all_) - U_;
  const auto xN = X_.template segment<NX>(nx_all_ - n, n);
  V.template segment<NX>(m_box_, n) = T_ - xN;
  V.template segment<NX>(m_box_ + n, n) = T_ + xN;
  const auto x0 = X_.template segment<NX>(0, n);
  for (int r = 0; r < n_c0_; ++r) V(off_c0_ + r) = B0_(off_c0_ + r) - s0_ * startRow(qp, r).dot(x0);
  for (int r = 0; r < n_cf_; ++r) V(off_cf_ + r) = B0_(off_cf_ + r) - termRow(qp, r).dot(xN);
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
void QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::initialPoint(const Problem& qp, WarmStart warm) noexcept {
  const int n = dims_.nx, m = dims_.nu, N = dims_.horizon;
  const Index mu = m_used_;
  const bool use_warm = warm != WarmStart::kCold && have_solution_;
  const int shift = warm == WarmStart::kShifted ? 1 : 0;
  if (use_warm) {
    for (int i = 0; i <= N; ++i) {
      const int j = std::min(i + shift, N);
      xs(X_, i) = sol_.x[j];
      segX(L_, Index{i} * n) = sol_.lam_xlo[j];
      segX(L_, nx_all_ + Index{i} * n) = sol_.lam_xhi[j];
    }
    for (int i = 0; i < N; ++i) {
      const int j = std::min(i + shift, N - 1);
      us(U_, i) = sol_.u[j];
      xs(Nu_, i) = sol_.nu[j];
      segU(L_, 2 * nx_all_ + Index{i} * m) = sol_.lam_ulo[j];
      segU(L_, 2 * nx_all_ + nu_all_ + Index{i} * m) = sol_.lam_uhi[j];
    }
    segX(L_, m_box_) = sol_.lam_soft_pos;
    segX(L_, m_box_ + n) = sol_.lam_soft_neg;
    T_ = sol_.t;
    L_.segment(off_c0_, n_c0_) = sol_.lam_start.head(n_c0_);
    L_.segment(off_cf_, n_cf_) = sol_.lam_terminal.head(n_cf_);
  } else {
    X_.setZero();
    U_.setZero();
    Nu_.setZero();
    T_.setOnes();
    if (n_c0_ > 0) xs(X_, 0) = qp.e0;
    L_.head(mu).setOnes();
  }
  if (fixed_start_) xs(X_, 0) = qp.x0_fixed;
  if (soft_) T_ = T_.cwiseMax(X_.template segment<NX>(nx_all_ - n, n).cwiseAbs() + VecX::Constant(n, S(1e-2)));
  computeConstraintValues(qp, V_);
  const S floor_s = use_warm ? S(settings_.warm_margin) : S(1);
  const S floor_l = use_warm ? S(settings_.warm_margin) : S(1);
  auto Sm = S_.head(mu).array();
  auto Lm = L_.head(mu).array();
  const auto Mm = mask();
  Sm = Mm * V_.head(mu).array().max(floor_s) + (S(1) - Mm);
  Lm = Mm * Lm.max(floor_l);
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::residuals(const Problem& qp) noexcept {
  const int n = dims_.nx, N = dims_.horizon;
  const Index mu = m_used_;
  // Cost gradient and dynamics residual.
  for (int i = 0; i < N; ++i) {
    xs(gJX_, i).noalias() = S(2) * qp.L[i] * xs(X_, i);
    xs(gJX_, i) += qp.q[i];
    us(gJU_, i).noalias() = S(2) * qp.R[i] * us(U_, i);
    us(gJU_, i) += qp.r[i];
    auto rpi = xs(rp_, i);
    rpi = xs(X_, i + 1) - qp.c[i];
    rpi.noalias() -= qp.A[i] * xs(X_, i);
    rpi.noalias() -= qp.B[i] * us(U_, i);
  }
  {
    auto g = xs(gJX_, N);
    g.noalias() = S(2) * qp.P * xs(X_, N);
    g += qp.p;
    if (soft_) g += qp.zq.cwiseProduct(xs(X_, N));
  }
  // Inequality residuals.
  computeConstraintValues(qp, V_);
  R_.head(mu) = ((V_.head(mu) - S_.head(mu)).array() * mask()).matrix();
  // Stationarity: ∇J − Σ λ ∇v + Eᵀν.
  statX_ = gJX_ - L_.segment(0, nx_all_) + L_.segment(nx_all_, nx_all_);
  statU_ = gJU_ - L_.segment(2 * nx_all_, nu_all_) + L_.segment(2 * nx_all_ + nu_all_, nu_all_);
  for (int i = 0; i < N; ++i) {
    xs(statX_, i + 1) += xs(Nu_, i);
    xs(statX_, i).noalias() -= qp.A[i].transpose() * xs(Nu_, i);
    us(statU_, i).noalias() -= qp.B[i].transpose() * xs(Nu_, i);
  }
  for (int r = 0; r < n_c0_; ++r) xs(statX_, 0) += (s0_ * L_(off_c0_ + r)) * startRow(qp, r);
  for (int r = 0; r < n_cf_; ++r) xs(statX_, N) += L_(off_cf_ + r) * termRow(qp, r);
  if (soft_) {
    xs(statX_, N) += L_.template segment<NX>(m_box_, n) - L_.template segment<NX>(m_box_ + n, n);
    statT_ = qp.zl - L_.template segment<NX>(m_box_, n) - L_.template segment<NX>(m_box_ + n, n);
  }
  if (fixed_start_) xs(statX_, 0).setZero();
  double st = std::max(static_cast<double>(statX_.cwiseAbs().maxCoeff()), static_cast<double>(statU_.cwiseAbs().maxCoeff()));
  if (soft_) st = std::max(st, static_cast<double>(statT_.cwiseAbs().maxCoeff()));
  double pr = static_cast<double>(rp_.cwiseAbs().maxCoeff());
  double cm = 0.0;
  if (mu > 0) {
    pr = std::max(pr, static_cast<double>(R_.head(mu).cwiseAbs().maxCoeff()));
    cm = static_cast<double>(S_.head(mu).dot(L_.head(mu)));
  }
  res_stat_ = st;
  if constexpr (std::is_same_v<S, float>) {
    double sc = std::max(static_cast<double>(gJX_.cwiseAbs().maxCoeff()), static_cast<double>(gJU_.cwiseAbs().maxCoeff()));
    if (mu > 0) sc = std::max(sc, static_cast<double>(L_.head(mu).cwiseAbs().maxCoeff()) * hmax_);
    sc = std::max(sc, static_cast<double>(Nu_.cwiseAbs().maxCoeff()) * abmax_);
    stat_scale_ = std::max(1.0, sc);
  }
  res_prim_ = pr;
  res_comp_ = cm;
  mu_ = m_active_ > S(0) ? S_.head(mu).dot(L_.head(mu)) / m_active_ : S(0);
  return std::isfinite(st + pr + cm);
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::factorize(const Problem& qp, Weights weights) noexcept {
  const int n = dims_.nx, N = dims_.horizon;
  const Index mu = m_used_;
  if (weights == Weights::kBarrier)
    W_.head(mu).array() = L_.head(mu).array() / S_.head(mu).array();
  else if (weights == Weights::kNone)
    W_.head(mu).setZero();
  const bool rows = weights != Weights::kNone;
  WX_ = W_.segment(0, nx_all_) + W_.segment(nx_all_, nx_all_);
  WU_ = W_.segment(2 * nx_all_, nu_all_) + W_.segment(2 * nx_all_ + nu_all_, nu_all_);
  if (reg_ > S(0)) {  // proximal term ρ‖dz‖² on every stage (float retry after a breakdown)
    WX_.array() += reg_;
    WU_.array() += reg_;
  }
  // Terminal Hessian.
  MatXX& PN = Pm_[N];
  PN = S(2) * qp.P;
  PN.diagonal() += xs(WX_, N);
  if (soft_) {
    const auto w1 = W_.template segment<NX>(m_box_, n);
    const auto w2 = W_.template segment<NX>(m_box_ + n, n);
    htt_ = w1 + w2;
    hxt_ = w2 - w1;
    // Schur complement of the eliminated t: (w1 + w2) − hxt²/htt = 4 w1 w2 / (w1 + w2), without
    // the cancellation of the difference form; with a proximal weight δ on t as well (htt =
    // w1 + w2 + δ) it is (4 w1 w2 + δ (w1 + w2)) / htt.
    if (reg_ > S(0)) {
      PN.diagonal() += qp.zq + (S(4) * w1.cwiseProduct(w2) + reg_ * htt_).cwiseQuotient(htt_ + VecX::Constant(n, reg_));
      htt_.array() += reg_;
    } else {
      PN.diagonal() += qp.zq + (S(4) * w1.cwiseProduct(w2)).cwiseQuotient(htt_);
    }
  }
  for (int r = 0; rows && r < n_cf_; ++r) {
    const S w = W_(off_cf_ + r);
    const auto h = termRow(qp, r);
    for (int j = 0; j < n; ++j) PN.col(j) += (w * h(j)) * h;
  }
  for (int i = N - 1; i >= 0; --i) {
    const MatXX& P = Pm_[i + 1];
    PB_.noalias() = P * qp.B[i];
    Re_ = S(2) * qp.R[i];
    Re_.diagonal() += us(WU_, i);
    Re_.noalias() += qp.B[i].transpose() * PB_;
    Ge_[i].noalias() = PB_.transpose() * qp.A[i];
    llt_[i] = Re_;
    if (!detail::smallCholesky(llt_[i])) return false;
    // Ĝ = L⁻¹ Ge (stored transposed, n×m), K = −L⁻ᵀ Ĝ, and Ge'K = −Ĝ'Ĝ.
    detail::smallForwardSolveT(llt_[i], Ge_[i], GhT_);
    detail::smallBackwardSolveT(llt_[i], GhT_, K_[i]);
    MatXX& Pi = Pm_[i];
    Pi = S(2) * qp.L[i];
    Pi.diagonal() += xs(WX_, i);
    if (i == 0 && rows) {
      for (int r = 0; r < n_c0_; ++r) {
        const S w = W_(off_c0_ + r);
        const auto h = startRow(qp, r);
        for (int j = 0; j < n; ++j) Pi.col(j) += (w * h(j)) * h;
      }
    }
    if constexpr (std::is_same_v<S, float>) {
      // Joseph form P_i = Q_i + Kᵀ R̃ K + (A + BK)ᵀ P (A + BK): a sum of semidefinite terms. The
      // classical form Q + AᵀPA − ĜᵀĜ cancels the large barrier weights of P (up to 1e10 near the
      // solution), which in single precision leaves P_i indefinite and breaks the next Cholesky.
      Qs_ = qp.A[i];
      Qs_.noalias() += qp.B[i] * K_[i];
      PA_.noalias() = P * Qs_;
      Pi.noalias() += Qs_.transpose() * PA_;
      Re_ = S(2) * qp.R[i];
      Re_.diagonal() += us(WU_, i);
      GhT_.noalias() = K_[i].transpose() * Re_;
      Pi.noalias() += GhT_ * K_[i];
    } else {
      PA_.noalias() = P * qp.A[i];
      Pi.noalias() += qp.A[i].transpose() * PA_;
      Pi.noalias() -= GhT_ * GhT_.transpose();
    }
  }
  if (!fixed_start_) {
    llt0_ = Pm_[0];
    if (!detail::smallCholesky(llt0_)) return false;
  }
  return true;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
void QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::backwardSweep(const Problem& qp) noexcept {
  // Step LQ: Hessian from factorize(), gradient r_d − Σ ∇v_jᵀ Yt_j with Yt = η/s − W r − λ (set
  // by the caller); the dynamics right-hand side is −r_p. Output dX, dU, dT and dν (in NuP_).
  const int n = dims_.nx, N = dims_.horizon;
  gX_ = statX_ - Y_.segment(0, nx_all_) + Y_.segment(nx_all_, nx_all_);
  gU_ = statU_ - Y_.segment(2 * nx_all_, nu_all_) + Y_.segment(2 * nx_all_ + nu_all_, nu_all_);
  for (int r = 0; r < n_c0_; ++r) xs(gX_, 0) += (s0_ * Y_(off_c0_ + r)) * startRow(qp, r);
  for (int r = 0; r < n_cf_; ++r) xs(gX_, N) += Y_(off_cf_ + r) * termRow(qp, r);
  if (soft_) {
    const auto y1 = Y_.template segment<NX>(m_box_, n);
    const auto y2 = Y_.template segment<NX>(m_box_ + n, n);
    gt_ = statT_ - y1 - y2;
    xs(gX_, N) += y1 - y2 - hxt_.cwiseProduct(gt_.cwiseQuotient(htt_));
  }
  pv_[N] = xs(gX_, N);
  for (int i = N - 1; i >= 0; --i) {
    tx_ = pv_[i + 1];
    tx_.noalias() -= Pm_[i + 1] * xs(rp_, i);  // P b + p with b = −r_p
    gu_ = us(gU_, i);
    gu_.noalias() += qp.B[i].transpose() * tx_;
    kv_[i] = -gu_;
    detail::smallCholeskySolve(llt_[i], kv_[i]);
    pv_[i] = xs(gX_, i);
    pv_[i].noalias() += qp.A[i].transpose() * tx_;
    pv_[i].noalias() += Ge_[i].transpose() * kv_[i];
  }
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
void QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::forwardSweep(const Problem& qp, const VecX* x0) noexcept {
  const int N = dims_.horizon;
  if (x0 != nullptr) {
    xs(dX_, 0) = *x0;
  } else if (fixed_start_) {
    xs(dX_, 0).setZero();
  } else {
    dx0_ = -pv_[0];
    detail::smallCholeskySolve(llt0_, dx0_);
    xs(dX_, 0) = dx0_;
  }
  for (int i = 0; i < N; ++i) {
    auto dui = us(dU_, i);
    dui = kv_[i];
    dui.noalias() += K_[i] * xs(dX_, i);
    auto dxn = xs(dX_, i + 1);
    dxn = -xs(rp_, i);
    dxn.noalias() += qp.A[i] * xs(dX_, i);
    dxn.noalias() += qp.B[i] * dui;
    auto dnu = xs(NuP_, i);
    dnu = -pv_[i + 1];
    dnu.noalias() -= Pm_[i + 1] * dxn;
  }
  if (soft_) dT_ = -(gt_ + hxt_.cwiseProduct(xs(dX_, N))).cwiseQuotient(htt_);
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
S QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::slackDirection(const Problem& qp) noexcept {
  // dS = R + Mask ∇v dz, dL = Yt − W Mask ∇v dz (Yt = η/S − W R − L); returns the largest α ≤ 1
  // with S + α dS ≥ 0 and L + α dL ≥ 0.
  const int n = dims_.nx, N = dims_.horizon;
  const Index mu = m_used_;
  V_.segment(0, nx_all_) = dX_;
  V_.segment(nx_all_, nx_all_) = -dX_;
  V_.segment(2 * nx_all_, nu_all_) = dU_;
  V_.segment(2 * nx_all_ + nu_all_, nu_all_) = -dU_;
  const auto dxN = xs(dX_, N);
  if (soft_) {
    V_.template segment<NX>(m_box_, n) = dT_ - dxN;
    V_.template segment<NX>(m_box_ + n, n) = dT_ + dxN;
  } else {
    V_.template segment<NX>(m_box_, n).setZero();
    V_.template segment<NX>(m_box_ + n, n).setZero();
  }
  const auto dx0 = xs(dX_, 0);
  for (int q = 0; q < n_c0_; ++q) V_(off_c0_ + q) = -(s0_ * startRow(qp, q).dot(dx0));
  for (int q = 0; q < n_cf_; ++q) V_(off_cf_ + q) = -termRow(qp, q).dot(dxN);
  auto a = V_.head(mu).array();
  a *= mask();
  dS_.head(mu).array() = R_.head(mu).array() + a;
  dL_.head(mu).array() = Y_.head(mu).array() - W_.head(mu).array() * a;
  // α = 1 / max(1, max_j −dS_j/S_j, max_j −dL_j/L_j); masked rows have dS = dL = L = 0, so the
  // dual ratio uses L + (1 − Mask) as denominator (no branch, vectorised reductions).
  const S rs = (-dS_.head(mu).array() / S_.head(mu).array()).maxCoeff();
  const S rl = (-dL_.head(mu).array() / (L_.head(mu).array() + invMask())).maxCoeff();
  return S(1) / std::max({S(1), rs, rl});
}


template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::infeasibilityCertificate(const Problem& qp) noexcept {
  // Farkas: y = (λ ≥ 0, ν) with −Σ λ_j ∇v_j + Eᵀν = 0 and Σ λ_j B0_j + Σ ν_iᵀ c_i < 0 proves that
  // no (x, u, t) satisfies v ≥ 0 and the dynamics. Test the normalised current multipliers.
  const int n = dims_.nx, N = dims_.horizon;
  const Index mu = m_used_;
  const S scale = std::max(L_.head(mu).maxCoeff(), Nu_.cwiseAbs().maxCoeff());
  if (!(scale > S(1) / std::sqrt(std::numeric_limits<S>::epsilon()) * S(10))) return false;
  gX_ = -L_.segment(0, nx_all_) + L_.segment(nx_all_, nx_all_);
  gU_ = -L_.segment(2 * nx_all_, nu_all_) + L_.segment(2 * nx_all_ + nu_all_, nu_all_);
  S dty = L_.head(mu).dot(B0_.head(mu));
  for (int i = 0; i < N; ++i) {
    xs(gX_, i + 1) += xs(Nu_, i);
    xs(gX_, i).noalias() -= qp.A[i].transpose() * xs(Nu_, i);
    us(gU_, i).noalias() -= qp.B[i].transpose() * xs(Nu_, i);
    dty += xs(Nu_, i).dot(qp.c[i]);
  }
  if (fixed_start_) {
    tx_.noalias() = qp.A[0] * qp.x0_fixed;
    dty += xs(Nu_, 0).dot(tx_);
    xs(gX_, 0).setZero();
  }
  for (int r = 0; r < n_c0_; ++r) xs(gX_, 0) += (s0_ * L_(off_c0_ + r)) * startRow(qp, r);
  for (int r = 0; r < n_cf_; ++r) xs(gX_, N) += L_(off_cf_ + r) * termRow(qp, r);
  S tres = 0;
  if (soft_) {
    xs(gX_, N) += L_.template segment<NX>(m_box_, n) - L_.template segment<NX>(m_box_ + n, n);
    tres = (L_.template segment<NX>(m_box_, n) + L_.template segment<NX>(m_box_ + n, n)).maxCoeff();
  }
  const S res = std::max({gX_.cwiseAbs().maxCoeff(), gU_.cwiseAbs().maxCoeff(), tres}) / scale;
  dty /= scale;
  const S zmax = std::max({X_.cwiseAbs().maxCoeff(), U_.cwiseAbs().maxCoeff(), S(1)});
  const S nvar = static_cast<S>(nx_all_ + nu_all_);
  return dty < S(0) && res * zmax * nvar < -dty * S(0.5);
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
double QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::objective(const Problem& qp) noexcept {
  const int N = dims_.horizon;
  double J = 0.0;
  for (int i = 0; i < N; ++i) {
    const auto& x = sol_.x[i];
    const auto& u = sol_.u[i];
    tx_.noalias() = qp.L[i] * x;
    gu_.noalias() = qp.R[i] * u;
    J += static_cast<double>(x.dot(tx_) + u.dot(gu_) + qp.q[i].dot(x) + qp.r[i].dot(u));
  }
  const auto& xN = sol_.x[N];
  tx_.noalias() = qp.P * xN;
  J += static_cast<double>(xN.dot(tx_) + qp.p.dot(xN));
  if (soft_) J += static_cast<double>(qp.zl.dot(xN.cwiseAbs()) + S(0.5) * qp.zq.dot(xN.cwiseAbs2()));
  return J;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
void QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::storeSolution() noexcept {
  const int n = dims_.nx, m = dims_.nu, N = dims_.horizon;
  for (int i = 0; i <= N; ++i) {
    sol_.x[i] = xs(X_, i);
    sol_.lam_xlo[i] = segX(L_, Index{i} * n);
    sol_.lam_xhi[i] = segX(L_, nx_all_ + Index{i} * n);
  }
  for (int i = 0; i < N; ++i) {
    sol_.u[i] = us(U_, i);
    sol_.nu[i] = xs(Nu_, i);
    sol_.lam_ulo[i] = segU(L_, 2 * nx_all_ + Index{i} * m);
    sol_.lam_uhi[i] = segU(L_, 2 * nx_all_ + nu_all_ + Index{i} * m);
  }
  sol_.lam_start.setZero();
  sol_.lam_terminal.setZero();
  sol_.lam_start.head(n_c0_) = L_.segment(off_c0_, n_c0_);
  sol_.lam_terminal.head(n_cf_) = L_.segment(off_cf_, n_cf_);
  sol_.lam_soft_pos = segX(L_, m_box_);
  sol_.lam_soft_neg = segX(L_, m_box_ + n);
  sol_.t = T_;
  have_solution_ = true;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::activeSetStartQp(const Problem& qp, Index mc, bool use_hint) noexcept {
  // Dense active set on min ½xᵀHx + gᵀx, b − Aᵀx ≥ 0 (H = L Lᵀ factored in llt0_): the working
  // set W (≤ n rows) is changed one row at a time, dropping the most negative multiplier or adding
  // the most violated row. With W: λ_W = (Â_WᵀÂ_W)⁻¹(a_Wᵀx_u − b_W), Â = L⁻¹A, x = x_u − H⁻¹A_Wλ_W.
  // Warm: W starts from the rows active in the previous solution. Gives up (→ dense IPM) when W
  // would exceed n rows, the Schur matrix is singular or the step budget is spent.
  const int n = dims_.nx;
  int k = 0;
  if (use_hint && have_solution_) {
    for (Index r = 0; r < mc && k < n; ++r) {
      const Index row = smap_(r);
      S lam = 0;
      if (row >= off_c0_) lam = sol_.lam_start(row - off_c0_);
      else if (row >= nx_all_) lam = sol_.lam_xhi[0](row - nx_all_);
      else lam = sol_.lam_xlo[0](row);
      if (lam > S(0) && lam > S(1e3) * std::numeric_limits<S>::epsilon()) {
        wset_[k] = r;
        AhT_.col(k) = asCol(qp, r);
        auto c = AhT_.col(k);
        detail::smallForward(llt0_, c);
        ++k;
      }
    }
  }
  const S feas = static_cast<S>(settings_.tolerance) * S(1e-3);
  const int max_steps = 4 * n + 8;
  for (int step = 0; step < max_steps; ++step) {
    ++screen_iterations_;
    // Solve the equality-constrained problem on W.
    x0s_ = xu_;
    if (k > 0) {
      auto Sk = schur_.topLeftCorner(k, k);
      for (int i = 0; i < k; ++i) {
        for (int j = 0; j <= i; ++j) Sk(i, j) = AhT_.col(i).dot(AhT_.col(j));
        lamw_(i) = asDot(qp, wset_[i], xu_) - bs(wset_[i]);
      }
      if (!detail::smallCholesky(Sk)) return false;
      auto lk = lamw_.head(k);
      detail::smallCholeskySolve(Sk, lk);
      tx_.setZero();
      for (int i = 0; i < k; ++i) tx_ += lamw_(i) * AhT_.col(i);
      detail::smallBackward(llt0_, tx_);
      x0s_ -= tx_;
      Index jmin = 0;
      const S lmin = lk.minCoeff(&jmin);
      if (lmin < S(0)) {  // drop the most negative multiplier
        for (int i = static_cast<int>(jmin); i + 1 < k; ++i) {
          wset_[i] = wset_[i + 1];
          AhT_.col(i) = AhT_.col(i + 1);
        }
        --k;
        continue;
      }
    }
    // Most violated row outside W.
    Index jv = -1;
    S vmin = -feas;
    for (Index r = 0; r < mc; ++r) {
      const S v = bs(r) - asDot(qp, r, x0s_);
      if (v < vmin) {
        bool in = false;
        for (int i = 0; i < k; ++i) in = in || wset_[i] == r;
        if (!in) {
          vmin = v;
          jv = r;
        }
      }
    }
    if (jv < 0) {
      auto lv = ls();
      lv.head(mc).setZero();
      for (int i = 0; i < k; ++i) lv(wset_[i]) = lamw_(i);
      return true;
    }
    if (k == n) return false;
    wset_[k] = jv;
    AhT_.col(k) = asCol(qp, jv);
    auto c = AhT_.col(k);
    detail::smallForward(llt0_, c);
    ++k;
  }
  return false;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::denseStartQp(const Problem& qp) noexcept {
  // min ½ xᵀ H x + gᵀ x  s.t. b_r − a_rᵀ x ≥ 0 (start polytope rows and finite x_0 bounds), with
  // H = Pm_[0], g = pv_[0] from the barrier-free Riccati sweep. Dense Mehrotra predictor-corrector.
  const int n = dims_.nx;
  Index mc = 0;
  for (int r = 0; r < n_c0_; ++r, ++mc) {
    smap_(mc) = off_c0_ + r;
  }
  for (int k = 0; k < n; ++k) {
    if (Mask_(k) != 0) {  // x_k − lo ≥ 0: a = −e_k
      smap_(mc) = k;
      ++mc;
    }
    if (Mask_(nx_all_ + k) != 0) {  // hi − x_k ≥ 0: a = e_k
      smap_(mc) = nx_all_ + k;
      ++mc;
    }
  }
  const MatXX& H = Pm_[0];
  const VecX& g = pv_[0];
  mc_ = mc;
  llt0_ = H;
  if (!detail::smallCholesky(llt0_)) return false;
  xu_ = -g;
  detail::smallCholeskySolve(llt0_, xu_);
  if (mc == 0) {
    x0s_ = xu_;
    return true;
  }
  if (activeSetStartQp(qp, mc, warm_hint_)) return true;
  if (warm_hint_ && activeSetStartQp(qp, mc, false)) return true;
  if (n_c0_ > 0) x0s_ = xs(X_, 0); else x0s_.setZero();  // X_ holds e0 / the warm x_0
  auto sv = ss().head(mc);
  auto lv = ls().head(mc);
  auto rv = rs().head(mc);
  auto wv = ws().head(mc);
  auto yv = ys().head(mc);
  auto dsv = dss().head(mc);
  auto dlv = dls().head(mc);
  auto adx = ads().head(mc);
  for (Index r = 0; r < mc; ++r) rv(r) = bs(r) - asDot(qp, r, x0s_);
  sv = rv.cwiseMax(S(1));
  lv.setOnes();
  const S tol = static_cast<S>(settings_.tolerance);
  const S tau = S(0.995);
  for (int it = 0; it < settings_.max_iterations; ++it) {
    ++screen_iterations_;
    rds_.noalias() = H * x0s_;
    rds_ += g;
    for (Index r = 0; r < mc; ++r) {
      rds_ += lv(r) * asCol(qp, r);
      rv(r) = bs(r) - asDot(qp, r, x0s_) - sv(r);
    }
    const S gap = sv.dot(lv);
    if (rds_.cwiseAbs().maxCoeff() <= tol && rv.cwiseAbs().maxCoeff() <= tol && gap <= tol) return true;
    const S mu = gap / static_cast<S>(mc);
    wv = lv.cwiseQuotient(sv);
    llt0_ = H;
    for (Index r = 0; r < mc; ++r) {
      const VecX& a = asCol(qp, r);
      for (int j = 0; j < n; ++j) llt0_.col(j) += (wv(r) * a(j)) * a;
    }
    if (!detail::smallCholesky(llt0_)) return false;
    S alpha = 0;
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 0) {
        yv = -wv.cwiseProduct(rv) - lv;
      } else {
        const S acc = (sv + alpha * dsv).dot(lv + alpha * dlv);
        const S ratio = acc / static_cast<S>(mc) / mu;
        const S smu = std::min(S(1), ratio * ratio * ratio) * mu;
        yv = ((S(smu) - dsv.array() * dlv.array()) / sv.array()).matrix() - wv.cwiseProduct(rv) - lv;
      }
      dxs_ = -rds_;
      for (Index r = 0; r < mc; ++r) dxs_ -= yv(r) * asCol(qp, r);
      detail::smallCholeskySolve(llt0_, dxs_);
      for (Index r = 0; r < mc; ++r) adx(r) = asDot(qp, r, dxs_);
      dsv = rv - adx;
      dlv = yv + wv.cwiseProduct(adx);
      const S ratio_s = (-dsv.array() / sv.array()).maxCoeff();
      const S ratio_l = (-dlv.array() / lv.array()).maxCoeff();
      alpha = S(1) / std::max({S(1), ratio_s, ratio_l});
    }
    alpha = std::min(S(1), tau * alpha);
    x0s_ += alpha * dxs_;
    sv += alpha * dsv;
    lv += alpha * dlv;
  }
  return false;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::screen(const Problem& qp) noexcept {
  const Index mu = m_used_;
  // Iterate z = 0, ν = 0, λ = 0: the residuals are the linear costs and −c.
  const bool fixed = fixed_start_;
  if (n_c0_ > 0) {
    X_.setZero();
    xs(X_, 0) = qp.e0;
  }
  x0_hint_ = xs(X_, 0);
  X_.setZero();
  U_.setZero();
  Nu_.setZero();
  T_.setZero();
  if (fixed) xs(X_, 0) = qp.x0_fixed;
  L_.head(mu).setZero();
  S_.head(mu).setOnes();
  // Residuals at z = 0, ν = 0, λ = 0: the linear costs and the dynamics offsets.
  const int N = dims_.horizon;
  for (int i = 0; i < N; ++i) {
    xs(statX_, i) = qp.q[i];
    us(statU_, i) = qp.r[i];
    xs(rp_, i) = -qp.c[i];
  }
  xs(statX_, N) = qp.p;
  if (fixed) {
    xs(statX_, 0).setZero();
    xs(rp_, 0).noalias() -= qp.A[0] * qp.x0_fixed;
  }
  R_.head(mu).setZero();
  Y_.head(mu).setZero();
  if (!factorize(qp, Weights::kNone)) return false;
  backwardSweep(qp);
  if (fixed) {
    forwardSweep(qp, nullptr);
  } else {
    xs(X_, 0) = x0_hint_;
    if (!denseStartQp(qp)) return false;
    xs(X_, 0).setZero();
    forwardSweep(qp, &x0s_);
  }
  // Candidate: z = dz (the start was 0), ν = dν.
  X_ += dX_;
  U_ += dU_;
  Nu_ = NuP_;
  computeConstraintValues(qp, V_);
  const S feas = -static_cast<S>(settings_.tolerance);
  if ((V_.head(mu).array() * mask() < feas).any()) return false;
  S_.head(mu).array() = mask() * V_.head(mu).array() + invMask();
  if (!fixed)
    for (Index r = 0; r < mc_; ++r) L_(smap_(r)) = dS_(r);  // ls()
  if (!residuals(qp)) return false;
  const double tol = settings_.tolerance;
  return res_stat_ <= tol * stat_scale_ && res_prim_ <= tol && res_comp_ <= tol;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
bool QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::polish(const Problem& qp) noexcept {
  const int N = dims_.horizon;
  const Index mu = m_used_;
  if (mu == 0 || !(m_active_ > S(0))) return false;
  // Keep the interior-point iterate (save) or put it back (restore, when the polish does not
  // pass; the exact residuals are then recomputed, since the interior point may go on).
  auto transfer = [&](bool save) noexcept {
    auto one = [save](auto& live, auto& kept) noexcept {
      if (save)
        kept = live;
      else
        live = kept;
    };
    one(X_, Xb_);
    one(U_, Ub_);
    one(Nu_, Nub_);
    one(T_, Tb_);
    one(L_, Lb_);
  };
  transfer(true);
  bool s_kept_in_ds = false;  // the last step overwrites S_ after keeping it in dS_ (no longer needed then)
  auto restore = [&]() noexcept {
    transfer(false);
    if (s_kept_in_ds) S_.head(mu) = dS_.head(mu);
    reg_ = S(0);
    (void)residuals(qp);
    return false;
  };
  // Weights relative to the largest Hessian entry h: ρ = 1e4 h on the active rows, δ = 1e-4 h on
  // every variable. ρ dominates the curvature, δ keeps singular directions factorisable, and
  // ρ/δ = 1e8 keeps each single-precision sweep a contraction (measured: ρ = h/√ε, δ = h√ε, i.e.
  // ρ/δ = 1/ε, stalls at 5e-3 from the double solution on the bench family; 1e4/1e-4 reaches 5e-4).
  S h = qp.P.cwiseAbs().maxCoeff();
  for (int i = 0; i < N; ++i) h = std::max({h, qp.L[i].cwiseAbs().maxCoeff(), qp.R[i].cwiseAbs().maxCoeff()});
  h = S(2) * std::max(h, std::numeric_limits<S>::min() / std::numeric_limits<S>::epsilon());
  const S eps = std::numeric_limits<S>::epsilon();
  const S rho = h * S(1e4);
  const S dreg = h * S(1e-4);
  // Rounding level of row j: 64 ε (1 + |b_j|). Sweeps stop when every active row holds to it and
  // the stationarity is within 2 ε of its scale (the rounding floor measured on the bench family
  // is 0.03-0.1 ε of the scale; 64 ε stops too early, at 2e-3 from the double solution).
  const auto row_tol = (S(64) * eps * (S(1) + B0_.head(mu).array().abs()));
  // Initial active set: λ_j > s_j (strictly complementary rows split cleanly; a weakly active row
  // may go either way, and both give nearly the same point). Inactive rows get λ = 0.
  for (Index j = 0; j < mu; ++j) Act_(j) = (Mask_(j) != 0 && L_(j) > S_(j)) ? 1 : 0;
  // Primal-dual active-set rounds: solve on the set, then move the active rows with λ < 0 out
  // and the inactive rows with v < 0 in; stop when the set repeats.
  constexpr int kRounds = 4;  // 3 suffice on the 14 000 measured float solves (2 do not)
  bool settled = false;
  for (int round = 0; round < kRounds && !settled; ++round) {
    L_.head(mu).array() *= act();
    W_.head(mu).array() = rho * act();
    reg_ = dreg;
    const bool ok = factorize(qp, Weights::kGiven);
    reg_ = S(0);
    if (!ok) return restore();
    for (int sweep = 0; sweep < settings_.polish_sweeps; ++sweep) {
      if (!residuals(qp)) return restore();
      if (sweep > 0) {
        const S vact = (act() * V_.head(mu).array().abs() - row_tol).maxCoeff();
        if (vact <= S(0) && res_stat_ <= 2.0 * static_cast<double>(eps) * stat_scale_) break;
      }
      // Y = −ρ v on the active rows, −λ = 0 on the others: the step then gives λ⁺ = λ − ρ v(z⁺).
      Y_.head(mu).array() = -rho * act() * V_.head(mu).array();
      solveDirection(qp);
      (void)slackDirection(qp);  // dL = Y − W ∇vᵀdz (the step length is not used)
      X_ += dX_;
      U_ += dU_;
      Nu_ += NuP_;
      if (soft_) T_ += dT_;
      if (fixed_start_) xs(X_, 0) = qp.x0_fixed;
      L_.head(mu) += dL_.head(mu);
    }
    computeConstraintValues(qp, V_);
    settled = true;
    for (Index j = 0; j < mu; ++j) {
      if (Mask_(j) == 0) continue;
      // Out: an active row whose multiplier turned negative. In: an inactive row violated beyond
      // the rounding level.
      const bool active = Act_(j) != 0;
      if (active ? L_(j) < S(0) : V_(j) < -row_tol(j)) {
        Act_(j) = active ? 0 : 1;
        settled = false;
      }
    }
  }
  // Verdict on exact residuals: the slack of every row is its value (clipped at 0, so a violated
  // row shows in the primal residual), the multipliers must be ≥ 0 up to the tolerance.
  const double tol = settings_.tolerance;
  const S lmin = L_.head(mu).minCoeff();
  if (!(static_cast<double>(lmin) >= -tol)) return restore();
  L_.head(mu) = L_.head(mu).cwiseMax(S(0));
  computeConstraintValues(qp, V_);
  dS_.head(mu) = S_.head(mu);
  s_kept_in_ds = true;
  S_.head(mu).array() = mask() * V_.head(mu).array().max(S(0)) + invMask();
  if (!residuals(qp)) return restore();
  if (!(res_stat_ <= tol * stat_scale_ && res_prim_ <= tol && res_comp_ <= tol)) return restore();
  mu_ = m_active_ > S(0) ? static_cast<S>(res_comp_) / m_active_ : S(0);
  return true;
}

template <class S, int NX, int NU, int NH, int NC0, int NCF, bool EXT>
SolveStatus QpSolver<S, NX, NU, NH, NC0, NCF, EXT>::solve(const Problem& qp, WarmStart warm) noexcept {
  info_ = QpInfo{};
  if (dims_.horizon < 1 || !loadProblem(qp)) {
    info_.status = SolveStatus::kInvalidInput;
    return info_.status;
  }
  screen_iterations_ = 0;
  warm_hint_ = warm != WarmStart::kCold;
  if (settings_.screening && !soft_) {
    if (screen(qp)) {
      info_.iterations = screen_iterations_;
      info_.stationarity = res_stat_;
      info_.primal = res_prim_;
      info_.complementarity = res_comp_;
      info_.status = SolveStatus::kSolved;
      info_.screened = true;
      storeSolution();
      info_.objective = objective(qp);
      return info_.status;
    }
  }
  bool warm_used = warm != WarmStart::kCold && have_solution_;
  initialPoint(qp, warm);
  const Index mu = m_used_;
  const S tau = S(0.995);
  int short_steps = 0, stall = 0;
  double best_gap = std::numeric_limits<double>::infinity();
  S sigma_floor = S(0);
  const double tol = settings_.tolerance;
  SolveStatus status = SolveStatus::kMaxIterations;
  bool polished = false;
  int it = 0;
  // Residuals are exact after residuals(); a Newton step of length α scales every linear residual
  // (stationarity, dynamics, slack) by exactly (1 − α), so between exact evaluations they are
  // updated, and convergence is always confirmed on exact residuals.
  bool exact = residuals(qp);
  if (!exact) {
    info_.status = SolveStatus::kNumericalFailure;
    return info_.status;
  }
  for (;; ++it) {
    bool converged = res_stat_ <= tol * stat_scale_ && res_prim_ <= tol && res_comp_ <= tol;
    if (converged && !exact) {
      if (!residuals(qp)) {
        status = SolveStatus::kNumericalFailure;
        break;
      }
      exact = true;
      converged = res_stat_ <= tol * stat_scale_ && res_prim_ <= tol && res_comp_ <= tol;
      // Single precision: the updated stationarity can drift from the exact one near the end
      // (inexact steps on barrier weights up to 1e10). Primal and gap have converged, so the
      // active set is known: polish there instead of iterating on.
      if (!converged && res_prim_ <= tol && res_comp_ <= tol && polishEnabled() && polish(qp)) {
        polished = true;
        status = SolveStatus::kSolved;
        break;
      }
    }
    if (converged) {
      status = SolveStatus::kSolved;
      break;
    }
    if (it >= settings_.max_iterations) break;
    if (it > 0 && infeasibilityCertificate(qp)) {
      status = SolveStatus::kInfeasible;
      break;
    }
    bool regularised = false;
    if (!factorize(qp)) {
      bool ok = false;
      if constexpr (std::is_same_v<S, float>) {
        // Breakdown in single precision: retry once with a proximal weight ρ = 10 ε max λ/s on
        // every stage (an inexact, damped Newton step); the residuals are then recomputed.
        reg_ = S(10) * std::numeric_limits<S>::epsilon() * std::max(S(1), W_.head(mu).maxCoeff());
        ok = factorize(qp);
        reg_ = S(0);
        regularised = true;
      }
      if (!ok) {
        status = SolveStatus::kNumericalFailure;
        break;
      }
    }
    auto ya = Y_.head(mu).array();
    const auto wa = W_.head(mu).array();
    const auto ra = R_.head(mu).array();
    const auto sa = S_.head(mu).array();
    const auto la = L_.head(mu).array();
    // Predictor (affine scaling): η = 0.
    ya = -wa * ra - la;
    solveDirection(qp);
    S alpha = slackDirection(qp);
    if (m_active_ > S(0)) {
      const auto dsa = dS_.head(mu).array();
      const auto dla = dL_.head(mu).array();
      const S acc = ((sa + alpha * dsa) * (la + alpha * dla)).sum();
      const S ratio = mu_ > S(0) ? acc / m_active_ / mu_ : S(0);
      // σμ, kept above a floor of 0.1·tol per pair: below it the barrier weights λ/s explode and
      // the factorisation breaks down before the (linear) residuals have converged.
      const S mu_floor = S(0.1) * static_cast<S>(tol) / m_active_;
      const S smu = std::max(mu_floor, std::min(S(1), std::max(sigma_floor, ratio * ratio * ratio)) * mu_);
      // Corrector: η = σμ − ΔS_aff ΔL_aff.
      ya = (mask() * smu - dsa * dla) / sa - wa * ra - la;
      solveDirection(qp);
      alpha = std::min(S(1), tau * slackDirection(qp));
    }
    const S shrink = S(1) - alpha;
    X_ += alpha * dX_;
    U_ += alpha * dU_;
    Nu_ += alpha * NuP_;
    if (soft_) {
      T_ += alpha * dT_;
      statT_ *= shrink;
    }
    if (fixed_start_) xs(X_, 0) = qp.x0_fixed;
    statX_ *= shrink;
    statU_ *= shrink;
    rp_ *= shrink;
    S_.head(mu) += alpha * dS_.head(mu);
    L_.head(mu) += alpha * dL_.head(mu);
    R_.head(mu) *= shrink;
    {
      const S gap = S_.head(mu).dot(L_.head(mu));
      mu_ = m_active_ > S(0) ? gap / m_active_ : S(0);
      res_comp_ = static_cast<double>(gap);
    }
    res_stat_ *= static_cast<double>(shrink);
    res_prim_ *= static_cast<double>(shrink);
    exact = false;
    if (regularised) {  // the (1 − α) update assumes an exact Newton step
      if (!residuals(qp)) {
        status = SolveStatus::kNumericalFailure;
        break;
      }
      exact = true;
    }
    if (!std::isfinite(res_comp_ + static_cast<double>(alpha))) {
      status = SolveStatus::kNumericalFailure;
      break;
    }
    // No progress (tiny steps, or a gap that has not fallen below 0.9 × its best for 4
    // iterations: Mehrotra's corrector can cycle from a poor warm start): restart cold once, and
    // after that keep σ ≥ 0.3 (more centring).
    if (res_comp_ < 0.9 * best_gap) {
      best_gap = res_comp_;
      stall = 0;
    } else {
      ++stall;
    }
    short_steps = alpha < S(1e-2) ? short_steps + 1 : 0;
    if (short_steps >= 3 || stall >= 4) {
      sigma_floor = S(0.3);
      stall = 0;
    }
    if (warm_used && sigma_floor > S(0)) {
      sigma_floor = S(0);
      best_gap = std::numeric_limits<double>::infinity();
      warm_used = false;
      short_steps = 0;
      initialPoint(qp, WarmStart::kCold);
      exact = residuals(qp);
      if (!exact) {
        status = SolveStatus::kNumericalFailure;
        break;
      }
    }
  }
  if (!polished && isUsable(status) && polishEnabled() && polish(qp)) {
    status = SolveStatus::kSolved;
    polished = true;
  }
  if (polished) {
    info_.polished = true;
    ++it;  // the polish costs about one iteration (one factorisation, a few vector sweeps)
  }
  info_.iterations = it + screen_iterations_;
  info_.stationarity = res_stat_;
  info_.primal = res_prim_;
  info_.complementarity = res_comp_;
  info_.status = status;
  if (isUsable(status)) {
    storeSolution();
    info_.objective = objective(qp);
  }
  return status;
}

}  // namespace tubewalk::runtime
