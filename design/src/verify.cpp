// Certificates in arithmetic that survives rounding (verify.hpp, decision 51).
#include "tubewalk/design/verify.hpp"

#include <glpk.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "parallel.hpp"
#include "proof_duals.hpp"
#include "tubewalk/core/assert.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "vertex_lp.hpp"

namespace tubewalk::design::verified {
namespace {

using core::Interval;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kUnit = std::numeric_limits<double>::epsilon() / 2.0;  // unit roundoff u

glp_prob* P(void* p) { return static_cast<glp_prob*>(p); }

/// glp_simplex from the current basis, once more from the standard basis when that fails
/// (GLPK's return code; `solves` counts the attempts). Terminal output off.
int simplexWithRetry(glp_prob* p, long& solves) {
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  int rc = glp_simplex(p, &parm);
  ++solves;
  if (rc != 0) {
    glp_std_basis(p);
    rc = glp_simplex(p, &parm);
    ++solves;
  }
  return rc;
}

/// max over x ∈ [lo, hi] and r ∈ [r.lo, r.hi] of r·x, rounded up.
double productRangeUp(const Interval& r, double lo, double hi) {
  const Interval a = r * Interval(lo);
  const Interval b = r * Interval(hi);
  return std::max(a.hi, b.hi);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

double rowFloor(double bound) { return std::max(std::abs(bound), 1e-12); }

}  // namespace

IMatrix toInterval(const MatrixXd& M) { return M.cast<Interval>(); }
IVector toInterval(const VectorXd& v) { return v.cast<Interval>(); }

IMatrix mul(const IMatrix& A, const IMatrix& B) {
  TUBEWALK_DEMAND(A.cols() == B.rows(), "verified::mul: sizes");
  IMatrix C(A.rows(), B.cols());
  for (Index i = 0; i < A.rows(); ++i)
    for (Index j = 0; j < B.cols(); ++j) {
      Interval s(0.0);
      for (Index k = 0; k < A.cols(); ++k) s += A(i, k) * B(k, j);
      C(i, j) = s;
    }
  return C;
}

IVector mul(const IMatrix& A, const IVector& x) {
  TUBEWALK_DEMAND(A.cols() == x.size(), "verified::mul: sizes");
  IVector y(A.rows());
  for (Index i = 0; i < A.rows(); ++i) {
    Interval s(0.0);
    for (Index k = 0; k < A.cols(); ++k) s += A(i, k) * x[k];
    y[i] = s;
  }
  return y;
}

double boxSupportUpper(const core::Box& W, const IVector& c) {
  TUBEWALK_DEMAND(W.dim() == c.size(), "verified::boxSupportUpper: sizes");
  Interval s(0.0);
  for (Index i = 0; i < c.size(); ++i) s += Interval(productRangeUp(c[i], W.lower[i], W.upper[i]));
  return s.hi;
}

core::Box inflated(const core::Box& W, double rel, double abs) {
  core::Box b = W;
  for (Index i = 0; i < W.dim(); ++i) {
    b.lower[i] = (Interval(W.lower[i]) - Interval(rel) * Interval(std::abs(W.lower[i])) - Interval(abs)).lo;
    b.upper[i] = (Interval(W.upper[i]) + Interval(rel) * Interval(std::abs(W.upper[i])) + Interval(abs)).hi;
  }
  return b;
}

double minEigenvalueLowerBound(const IMatrix& M) {
  const Index n = M.rows();
  TUBEWALK_DEMAND(M.cols() == n, "minEigenvalueLowerBound: square matrix");
  if (n == 0) return kInf;
  // Midpoint (symmetrised) and radius: every symmetric matrix in M is mid + E, ‖E‖₂ ≤ ‖rad‖_F.
  MatrixXd mid(n, n);
  Interval radF(0.0);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      const Interval& a = M(i, j);
      const Interval& b = M(j, i);
      if (!std::isfinite(a.lo) || !std::isfinite(a.hi)) return -kInf;
      mid(i, j) = 0.5 * (a.mid() + b.mid());
      // distance from mid(i,j) to the farthest end of a (covers the symmetrisation too)
      const double r = std::max((Interval(a.hi) - Interval(mid(i, j))).hi, (Interval(mid(i, j)) - Interval(a.lo)).hi);
      radF += Interval(r) * Interval(r);
    }
  const double rad = sqrt(radF).hi;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(mid, Eigen::EigenvaluesOnly);
  const double lam = es.eigenvalues().minCoeff();
  double scale = 0.0;
  for (Index i = 0; i < n; ++i) scale = std::max(scale, mid.row(i).cwiseAbs().sum());
  const double gamma = (Interval(static_cast<double>(n + 1) * kUnit) / (Interval(1.0) - Interval(static_cast<double>(n + 1) * kUnit))).hi;
  // Shift s below the computed eigenvalue; if the floating-point Cholesky of fl(mid − sI) runs to
  // completion, then (Demmel) fl(mid − sI) + ΔA = RᵀR with ‖ΔA‖₂ ≤ 2γ_{n+1} tr⁺, and the
  // diagonal subtraction adds at most u·max|ã_ii|. Hence λ_min(mid) ≥ s − those terms.
  for (double backoff : {1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2}) {
    const double s = lam - backoff * std::max(scale, 1e-300);
    MatrixXd At = mid;
    for (Index i = 0; i < n; ++i) At(i, i) = mid(i, i) - s;
    Eigen::LLT<MatrixXd> llt(At);
    if (llt.info() != Eigen::Success) continue;
    const MatrixXd& Lc = llt.matrixLLT();
    bool finite = true;
    Interval tr(0.0);
    double maxdiag = 0.0;
    for (Index i = 0; i < n; ++i) {
      if (!(Lc(i, i) > 0.0) || !std::isfinite(Lc(i, i))) finite = false;
      tr += Interval(std::max(At(i, i), 0.0));
      maxdiag = std::max(maxdiag, std::abs(At(i, i)));
    }
    if (!finite) continue;
    const Interval loss = Interval(2.0) * Interval(gamma) * Interval(tr.hi) + Interval(kUnit) * Interval(maxdiag) +
                          Interval(rad) + Interval(1e-300);
    return (Interval(s) - loss).lo;
  }
  return -kInf;
}

IMatrix closedLoopEnclosure(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K) {
  const IMatrix BK = mul(toInterval(B), toInterval(K));
  IMatrix Phi = toInterval(A);
  for (Index i = 0; i < Phi.rows(); ++i)
    for (Index j = 0; j < Phi.cols(); ++j) Phi(i, j) = Phi(i, j) - BK(i, j);
  return Phi;
}

double decreaseMarginLowerBound(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K, const MatrixXd& Pk,
                                const MatrixXd& Pj, const MatrixXd& L, const MatrixXd& R) {
  const IMatrix Phi = closedLoopEnclosure(A, B, K);
  const IMatrix PhiT = Phi.transpose();
  const IMatrix IK = toInterval(K);
  const IMatrix M1 = mul(mul(PhiT, toInterval(Pj)), Phi);
  const IMatrix M2 = mul(mul(IK.transpose(), toInterval(R)), IK);
  IMatrix M = toInterval(Pk);
  for (Index i = 0; i < M.rows(); ++i)
    for (Index j = 0; j < M.cols(); ++j) M(i, j) = M(i, j) - M1(i, j) - Interval(L(i, j)) - M2(i, j);
  return minEigenvalueLowerBound(M);
}

// -------------------------------------------------------------------------------------------
// VerifiedPolytope

VerifiedPolytope::VerifiedPolytope(const core::HPolytope& S) : S_(S) {
  const Index n = S.dim();
  const Index r = S.rows();
  if (n == 0) {
    why_ = "zero-dimensional set";
    return;
  }
  for (Index i = 0; i < r; ++i) {
    if (!std::isfinite(S.h[i]) || !S.H.row(i).allFinite()) {
      why_ = "row " + std::to_string(i) + " is not finite";
      return;
    }
    if (S.h[i] < 0.0) {
      why_ = "0 is not in the set (row " + std::to_string(i) + " has bound " + fmt(S.h[i]) + " < 0)";
      return;
    }
  }
  glp_term_out(GLP_OFF);
  glp_prob* p = glp_create_prob();
  prob_ = p;
  glp_set_obj_dir(p, GLP_MAX);
  if (r > 0) glp_add_rows(p, static_cast<int>(r));
  glp_add_cols(p, static_cast<int>(n));
  for (int j = 1; j <= n; ++j) glp_set_col_bnds(p, j, GLP_FR, 0.0, 0.0);
  std::vector<int> ia = {0}, ja = {0};
  std::vector<double> ar = {0.0};
  for (Index i = 0; i < r; ++i) {
    glp_set_row_bnds(p, static_cast<int>(i + 1), GLP_UP, 0.0, S.h[i]);
    for (Index j = 0; j < n; ++j)
      if (S.H(i, j) != 0.0) {
        ia.push_back(static_cast<int>(i + 1));
        ja.push_back(static_cast<int>(j + 1));
        ar.push_back(S.H(i, j));
      }
  }
  glp_load_matrix(p, static_cast<int>(ar.size()) - 1, ia.data(), ja.data(), ar.data());
  // 1. Approximate box by plain LPs (free columns).
  VectorXd approx(2 * n);
  for (Index k = 0; k < 2 * n; ++k) {
    for (int j = 1; j <= n; ++j) glp_set_obj_coef(p, j, 0.0);
    glp_set_obj_coef(p, static_cast<int>(k % n + 1), k < n ? 1.0 : -1.0);
    const int rc = simplexWithRetry(p, solves_);
    if (rc != 0 || glp_get_status(p) != GLP_OPT) {
      why_ = "bounding box LP for coordinate " + std::to_string(k % n) + " did not solve (unbounded or failed)";
      return;
    }
    approx[k] = std::max(0.0, glp_get_obj_val(p));
  }
  // 2. Proved box: bound ±x_j over S ∩ B'' with B'' = 2·approx + margin as column bounds. If
  // every bound is strictly inside B'', S ⊆ box (convexity, 0 ∈ S ∩ int B'').
  core::Box outer{VectorXd(n), VectorXd(n)};
  for (Index j = 0; j < n; ++j) {
    const double w = std::max({approx[j], approx[n + j], 1e-12});
    outer.upper[j] = 2.0 * approx[j] + 0.5 * w + 1e-9;
    outer.lower[j] = -(2.0 * approx[n + j] + 0.5 * w + 1e-9);
    glp_set_col_bnds(p, static_cast<int>(j + 1), GLP_DB, outer.lower[j], outer.upper[j]);
  }
  box_ = core::Box(VectorXd(n), VectorXd(n));
  for (Index k = 0; k < 2 * n; ++k) {
    VectorXd c = VectorXd::Zero(n);
    c[k % n] = k < n ? 1.0 : -1.0;
    const double ub = boundWith(toInterval(c), outer);
    const Index j = k % n;
    if (k < n) {
      if (!(ub < outer.upper[j])) {
        why_ = "bounding box of coordinate " + std::to_string(j) + " not proved";
        return;
      }
      box_.upper[j] = ub;
    } else {
      if (!(-ub > outer.lower[j])) {
        why_ = "bounding box of coordinate " + std::to_string(j) + " not proved";
        return;
      }
      box_.lower[j] = -ub;
    }
  }
  for (int j = 1; j <= n; ++j) glp_set_col_bnds(p, j, GLP_DB, box_.lower[j - 1], box_.upper[j - 1]);
  ok_ = true;
}

VerifiedPolytope::~VerifiedPolytope() {
  if (prob_ != nullptr) glp_delete_prob(P(prob_));
}

VerifiedPolytope::VerifiedPolytope(VerifiedPolytope&& o) noexcept
    : prob_(o.prob_), S_(std::move(o.S_)), box_(std::move(o.box_)), ok_(o.ok_), why_(std::move(o.why_)), solves_(o.solves_), rows_(std::move(o.rows_)) {
  o.prob_ = nullptr;
  o.ok_ = false;
}

VerifiedPolytope& VerifiedPolytope::operator=(VerifiedPolytope&& o) noexcept {
  if (this != &o) {
    if (prob_ != nullptr) glp_delete_prob(P(prob_));
    prob_ = o.prob_;
    S_ = std::move(o.S_);
    box_ = std::move(o.box_);
    ok_ = o.ok_;
    why_ = std::move(o.why_);
    solves_ = o.solves_;
    rows_ = std::move(o.rows_);
    o.prob_ = nullptr;
    o.ok_ = false;
  }
  return *this;
}

double VerifiedPolytope::supportUpper(const IVector& c) {
  if (!ok_) return kInf;
  TUBEWALK_DEMAND(c.size() == S_.dim(), "VerifiedPolytope::supportUpper: size");
  return boundWith(c, box_);
}

std::vector<std::pair<int, double>> VerifiedPolytope::multipliers(const IVector& c) {
  glp_prob* p = P(prob_);
  const Index n = S_.dim();
  const Index r = S_.rows();
  // Multipliers y ≥ 0 (any are valid; zero when the LP failed: then the bound is the box's).
  // First from the last vertex basis by primal simplex steps (b is fixed, only c changes between
  // queries; decision 102), else from GLPK.
  VectorXd y = VectorXd::Zero(r);
  VectorXd cm(n);
  for (Index j = 0; j < n; ++j) cm[j] = c[j].mid();
  bool warm = false;
  if (static_cast<Index>(rows_.size()) == n) {
    std::vector<int> rows = rows_;
    VectorXd x, lambda;
    const double hs = std::max(1.0, S_.h.cwiseAbs().maxCoeff());
    if (detail::primalSimplex(S_.H, S_.h, cm, rows, 1e-10 * hs, 1e-12 * (1.0 + cm.lpNorm<Eigen::Infinity>()), 40, x,
                              lambda)) {
      ++solves_;
      for (Index i = 0; i < n; ++i) y[rows[static_cast<std::size_t>(i)]] = std::max(0.0, lambda[i]);
      rows_ = std::move(rows);
      warm = true;
    }
  }
  if (!warm) {
    for (Index j = 0; j < n; ++j) glp_set_obj_coef(p, static_cast<int>(j + 1), cm[j]);
    const int rc = simplexWithRetry(p, solves_);
    if (rc == 0 && glp_get_status(p) == GLP_OPT) {
      for (Index i = 0; i < r; ++i) y[i] = std::max(0.0, glp_get_row_dual(p, static_cast<int>(i + 1)));
      // Keep the basis for the next query when it is a vertex of S itself (every column basic).
      std::vector<int> rows;
      bool vertex = true;
      for (Index j = 0; j < n && vertex; ++j) vertex = glp_get_col_stat(p, static_cast<int>(j + 1)) == GLP_BS;
      for (Index i = 0; i < r && vertex; ++i)
        if (glp_get_row_stat(p, static_cast<int>(i + 1)) != GLP_BS) rows.push_back(static_cast<int>(i));
      if (vertex && static_cast<Index>(rows.size()) == n) rows_ = std::move(rows);
    }
  }
  std::vector<std::pair<int, double>> nz;
  for (Index i = 0; i < r; ++i)
    if (y[i] != 0.0) nz.emplace_back(static_cast<int>(i), y[i]);
  return nz;
}

namespace {
/// The residual r = c − Hᵀy of dualBound in intervals (it depends on H, y and c only, not on the
/// right-hand side or the box: the inflation sweeps of rpiCheckInflated share it, decision 167).
void dualResidual(const MatrixXd& H, const std::vector<std::pair<int, double>>& y, const IVector& c, Interval* r) {
  for (Index j = 0; j < H.cols(); ++j) {
    Interval rj = c[j];
    for (const auto& [i, yi] : y)
      if (H(i, j) != 0.0) rj -= Interval(yi) * Interval(H(i, j));
    r[j] = rj;
  }
}
/// dualBound from its residual: yᵀh + max_{x∈B} rᵀx, or the box's own bound when smaller; the
/// same operations in the same order as computing the residual on the way.
double dualBoundFrom(const VectorXd& h, const std::vector<std::pair<int, double>>& y, const IVector& c,
                     const Interval* r, const core::Box& B) {
  const Index n = c.size();
  Interval total(0.0);
  for (const auto& [i, yi] : y) total += Interval(yi) * Interval(h[i]);
  for (Index j = 0; j < n; ++j) total += Interval(productRangeUp(r[j], B.lower[j], B.upper[j]));
  // A bound without multipliers (the box alone) is valid too: take the smaller.
  Interval boxOnly(0.0);
  for (Index j = 0; j < n; ++j) boxOnly += Interval(productRangeUp(c[j], B.lower[j], B.upper[j]));
  return std::min(total.hi, boxOnly.hi);
}
}  // namespace

double VerifiedPolytope::dualBound(const core::HPolytope& S, const std::vector<std::pair<int, double>>& y,
                                   const IVector& c, const core::Box& B) {
  // r = c − Hᵀy in intervals; bound = yᵀh + max_{x∈B} rᵀx.
  constexpr Index kLocal = 16;
  std::array<Interval, kLocal> local;
  std::vector<Interval> heap(S.dim() > kLocal ? static_cast<std::size_t>(S.dim()) : 0);
  Interval* r = S.dim() > kLocal ? heap.data() : local.data();
  dualResidual(S.H, y, c, r);
  return dualBoundFrom(S.h, y, c, r, B);
}

double VerifiedPolytope::boundWith(const IVector& c, const core::Box& B) { return dualBound(S_, multipliers(c), c, B); }

// -------------------------------------------------------------------------------------------
// Checks

namespace {

/// Counts one inequality value ≤ bound; `where()` names it, called only when it is the new worst
/// (the names cost more than the arithmetic on large checks).
template <class Where>
void account(CheckResult& res, double value, double bound, const Where& where) {
  ++res.checks;
  const double rel = (Interval(bound) - Interval(value)).lo / rowFloor(bound);
  if (res.checks == 1 || rel < res.worst_slack) {
    res.worst_slack = rel;
    res.where = where();
  }
}

/// The same stored set (sizes, then every double).
bool sameSet(const core::HPolytope& a, const core::HPolytope& b) {
  return a.H.rows() == b.H.rows() && a.H.cols() == b.H.cols() && a.H == b.H && a.h == b.h;
}

/// Queries per block of supportUpperAll (fixed, like kRowBlock below).
constexpr std::size_t kQueryBlock = 256;

/// VerifiedPolytope(S).supportUpper(c) for every c, in fixed blocks of queries on parallel threads
/// with one VerifiedPolytope each (S must give an ok() one).
std::vector<double> supportUpperAll(const core::HPolytope& S, const std::vector<IVector>& cs) {
  std::vector<double> out(cs.size());
  const long blocks = static_cast<long>((cs.size() + kQueryBlock - 1) / kQueryBlock);
  detail::parallelFor(blocks, [&](long b) {
    const GlpkThreadScope scope;
    VerifiedPolytope V(S);
    const auto k1 = std::min(cs.size(), static_cast<std::size_t>(b + 1) * kQueryBlock);
    for (auto k = static_cast<std::size_t>(b) * kQueryBlock; k < k1; ++k) out[k] = V.supportUpper(cs[k]);
  });
  return out;
}

/// Rows per block of the parallel checks: fixed, so the blocks (and the warm-start chains of
/// their LPs) do not depend on the number of threads.
constexpr Index kRowBlock = 8;

}  // namespace

CheckResult rpiCheck(const core::HPolytope& Z, const std::vector<std::vector<IMatrix>>& loops,
                     const std::vector<core::Box>& W, double slack) {
  CheckResult res;
  TUBEWALK_DEMAND(loops.size() == W.size(), "rpiCheck: loops and W per node");
  VerifiedPolytope V(Z);
  if (!V.ok()) {
    res.where = "Z_x: " + V.why();
    res.worst_slack = -kInf;
    return res;
  }
  for (Index r = 0; r < Z.rows(); ++r) {
    const IVector t = toInterval(VectorXd(Z.H.row(r).transpose()));
    for (std::size_t i = 0; i < loops.size(); ++i) {
      const double hw = boxSupportUpper(W[i], t);
      for (std::size_t v = 0; v < loops[i].size(); ++v) {
        const IVector c = mul(loops[i][v].transpose(), t);
        const double value = (Interval(V.supportUpper(c)) + Interval(hw)).hi;
        account(res, value, Z.h[r], [&] {
          return "row " + std::to_string(r) + ", node index " + std::to_string(i) + ", vertex " + std::to_string(v);
        });
      }
    }
  }
  res.holds = res.checks > 0 && res.worst_slack >= slack;
  return res;
}

namespace {
/// rpiCheckInflated; with `given` of one list per query, its multipliers instead of the LPs
/// (decision 173; entries that are not finite and ≥ 0 or name no row of Z are dropped, which
/// leaves y ≥ 0: any such y gives a valid bound).
InflatedCheck inflatedCheck(const core::HPolytope& Z, const std::vector<std::vector<IMatrix>>& loops,
                            const std::vector<core::Box>& W, double slack, const std::vector<double>& inflations,
                            const std::vector<std::vector<std::pair<int, double>>>* given) {
  InflatedCheck out;
  TUBEWALK_DEMAND(loops.size() == W.size(), "rpiCheckInflated: loops and W per node");
  VerifiedPolytope V(Z);
  if (!V.ok()) {
    out.check.where = "Z_x: " + V.why();
    out.check.worst_slack = -kInf;
    return out;
  }
  // One query per (row, node, loop), in rpiCheck's order; the multipliers of each, from one
  // VerifiedPolytope per block of rows (LPs warm-started along the block).
  struct Query {
    Index row;
    std::size_t node, loop;
    IVector c;
    double hw;
    std::vector<std::pair<int, double>> y;
  };
  std::size_t per_row = 0;  // queries of one row
  for (const auto& l : loops) per_row += l.size();
  std::vector<Query> q(static_cast<std::size_t>(Z.rows()) * per_row);
  const bool use_given = given != nullptr && given->size() == q.size();
  std::vector<IMatrix> loopsT;  // Φᵀ once per loop, not per query
  for (const auto& l : loops)
    for (const IMatrix& L : l) loopsT.push_back(L.transpose());
  // Each row's queries (and their given multipliers) are pure functions of the row: in parallel.
  detail::parallelFor(static_cast<long>(Z.rows()), [&](long rr) {
    const auto r = static_cast<Index>(rr);
    const IVector t = toInterval(VectorXd(Z.H.row(r).transpose()));
    std::size_t k = static_cast<std::size_t>(r) * per_row, lt = 0;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      const double hw = boxSupportUpper(W[i], t);
      for (std::size_t v = 0; v < loops[i].size(); ++v, ++k, ++lt) {
        q[k] = {r, i, v, mul(loopsT[lt], t), hw, {}};
        if (use_given)
          for (const auto& [yi_row, yi] : (*given)[k])
            if (yi_row >= 0 && yi_row < Z.rows() && std::isfinite(yi) && yi > 0.0) q[k].y.emplace_back(yi_row, yi);
      }
    }
  });
  if (!use_given) {
    const long blocks = static_cast<long>((Z.rows() + kRowBlock - 1) / kRowBlock);
    detail::parallelFor(blocks, [&](long b) {
      const GlpkThreadScope scope;
      VerifiedPolytope Vb(Z);
      const auto r0 = static_cast<std::size_t>(b * kRowBlock);
      const auto r1 = static_cast<std::size_t>(std::min<Index>((b + 1) * kRowBlock, Z.rows()));
      for (std::size_t k = r0 * per_row; k < r1 * per_row; ++k) q[k].y = Vb.multipliers(q[k].c);
    });
  }
  out.multipliers.H = Z.H;
  for (const auto& l : loops) out.multipliers.loops_per_node.push_back(l.size());
  out.multipliers.y.reserve(q.size());
  for (const Query& x : q) out.multipliers.y.push_back(x.y);
  // The residuals c − Hᵀy of every query, once: Z and its inflations Z_s share H (decision 167).
  const Index n = Z.dim();
  const long vblocks = static_cast<long>((q.size() + kQueryBlock - 1) / kQueryBlock);
  std::vector<Interval> resid(q.size() * static_cast<std::size_t>(n));
  detail::parallelFor(vblocks, [&](long b) {
    const auto k1 = std::min(q.size(), static_cast<std::size_t>(b + 1) * kQueryBlock);
    for (auto k = static_cast<std::size_t>(b) * kQueryBlock; k < k1; ++k)
      dualResidual(Z.H, q[k].y, q[k].c, resid.data() + k * static_cast<std::size_t>(n));
  });
  // The bounds of a sweep in parallel (each is a pure function of its query), then counted in
  // rpiCheck's order on one thread: the same worst row and place as a sequential sweep (decision 162).
  std::vector<double> values(q.size());
  auto check = [&](const core::HPolytope& S, const core::Box& box) {
    CheckResult res;
    detail::parallelFor(vblocks, [&](long b) {
      const auto k1 = std::min(q.size(), static_cast<std::size_t>(b + 1) * kQueryBlock);
      for (auto k = static_cast<std::size_t>(b) * kQueryBlock; k < k1; ++k)
        values[k] = (Interval(dualBoundFrom(S.h, q[k].y, q[k].c, resid.data() + k * static_cast<std::size_t>(n), box)) +
                     Interval(q[k].hw))
                        .hi;
    });
    for (std::size_t k = 0; k < q.size(); ++k) {
      const Query& x = q[k];
      const double value = values[k];
      account(res, value, S.h[x.row], [&] {
        return "row " + std::to_string(x.row) + ", node index " + std::to_string(x.node) + ", vertex " +
               std::to_string(x.loop);
      });
    }
    res.holds = res.checks > 0 && res.worst_slack >= slack;
    return res;
  };
  out.check = check(Z, V.box());
  // The slack of every query at the inflation s, predicted from its value at s = 0 (decision 156):
  // Z_s = (1 + s) Z scales y·h (and the box term, ~1e-16 of it) by 1 + s while h_W stays, so
  // value_s = (1 + s)(value_0 − h_W) + h_W against the bound (1 + s) h_r. An inflation whose
  // predicted worst slack is below half the required one is not checked: its check could only fail
  // (the prediction errs by the rounding, ~1e-13, against a margin of half the slack), and a failing
  // check is never kept. Every inflation that is checked is checked in full, as before.
  const bool predict = !out.check.holds && slack > 0.0 && std::all_of(values.begin(), values.end(), [](double v) {
    return std::isfinite(v);
  });
  auto predictedSlack = [&](double s) {
    double worst = kInf;
    for (std::size_t k = 0; k < q.size(); ++k) {
      const double bound = Z.h[q[k].row] * (1.0 + s);
      const double value = (1.0 + s) * (values[k] - q[k].hw) + q[k].hw;
      worst = std::min(worst, (bound - value) / rowFloor(bound));
    }
    return worst;
  };
  for (double s : inflations) {
    if (out.check.holds) break;
    if (predict && predictedSlack(s) < 0.5 * slack) continue;
    const core::HPolytope Zs(Z.H, Z.h * (1.0 + s));
    VerifiedPolytope Vs(Zs);
    if (!Vs.ok()) continue;  // rpiCheck of Zs would fail at its construction
    CheckResult c2 = check(Zs, Vs.box());
    if (c2.holds) {
      out.check = std::move(c2);
      out.inflation = s;
    }
  }
  return out;
}
}  // namespace

InflatedCheck rpiCheckInflated(const core::HPolytope& Z, const std::vector<std::vector<IMatrix>>& loops,
                               const std::vector<core::Box>& W, double slack, const std::vector<double>& inflations) {
  return inflatedCheck(Z, loops, W, slack, inflations, nullptr);
}

}  // namespace tubewalk::design::verified

namespace tubewalk::design {
verified::InflatedCheck detail::rpiCheckInflatedWith(const core::HPolytope& Z,
                                                     const std::vector<std::vector<verified::IMatrix>>& loops,
                                                     const std::vector<core::Box>& W, double slack,
                                                     const std::vector<double>& inflations, const QueryMultipliers& y) {
  return verified::inflatedCheck(Z, loops, W, slack, inflations, &y);
}
}  // namespace tubewalk::design

namespace tubewalk::design::verified {

CheckResult graphRpiCheck(const std::vector<core::HPolytope>& sets, const std::vector<std::vector<IMatrix>>& loops,
                          const std::vector<core::Box>& W, const std::vector<std::vector<int>>& successors,
                          double slack) {
  CheckResult res;
  const std::size_t N = sets.size();
  TUBEWALK_DEMAND(loops.size() == N && W.size() == N && successors.size() == N, "graphRpiCheck: list sizes");
  for (std::size_t i = 0; i < N; ++i) {
    VerifiedPolytope V(sets[i]);
    if (!V.ok()) {
      res.where = "Z(" + std::to_string(i) + "): " + V.why();
      res.worst_slack = -kInf;
      res.holds = false;
      return res;
    }
    for (int js : successors[i]) {
      const auto j = static_cast<std::size_t>(js);
      TUBEWALK_DEMAND(j < N, "graphRpiCheck: successor index");
      for (Index r = 0; r < sets[j].rows(); ++r) {
        const IVector t = toInterval(VectorXd(sets[j].H.row(r).transpose()));
        const double hw = boxSupportUpper(W[i], t);
        for (std::size_t v = 0; v < loops[i].size(); ++v) {
          const double value = (Interval(V.supportUpper(mul(loops[i][v].transpose(), t))) + Interval(hw)).hi;
          account(res, value, sets[j].h[r], [&] {
            return "edge index " + std::to_string(i) + " -> " + std::to_string(j) + ", row " + std::to_string(r) +
                   ", vertex " + std::to_string(v);
          });
        }
      }
    }
  }
  res.holds = res.checks > 0 && res.worst_slack >= slack;
  return res;
}

CheckResult invarianceCheck(const std::vector<core::HPolytope>& sets, const std::vector<std::vector<IMatrix>>& loops,
                            const std::vector<std::vector<int>>& successors, double slack,
                            const SupportMultipliers* hint) {
  CheckResult res;
  const std::size_t N = sets.size();
  TUBEWALK_DEMAND(loops.size() == N && successors.size() == N, "invarianceCheck: list sizes");
  for (std::size_t i = 0; i < N; ++i) {
    VerifiedPolytope V(sets[i]);
    if (!V.ok()) {
      res.where = "X(" + std::to_string(i) + "): " + V.why();
      res.worst_slack = -kInf;
      res.holds = false;
      return res;
    }
    // Successors with the same set (a common tube, scaled alike) ask the same questions: their
    // support bounds are computed once (decision 152) and counted for each successor as before.
    std::vector<std::size_t> distinct, alias;
    for (int js : successors[i]) {
      const auto j = static_cast<std::size_t>(js);
      TUBEWALK_DEMAND(j < N, "invarianceCheck: successor index");
      std::size_t a = distinct.size();
      for (std::size_t d = 0; d < distinct.size(); ++d)
        if (sameSet(sets[distinct[d]], sets[j])) a = d;
      if (a == distinct.size()) distinct.push_back(j);
      alias.push_back(a);
    }
    // The hint's multipliers serve node i when X(i) has the hint's rows and node i its number of
    // loops (the query index is then row-major as in rpiCheckInflated); per successor set, when
    // X(j) has the hint's rows too.
    auto hintRows = [&](const core::HPolytope& S) {
      return S.H.rows() == hint->H.rows() && S.H.cols() == hint->H.cols() && S.H == hint->H;
    };
    const bool hint_i = hint != nullptr && i < hint->loops_per_node.size() && hint->loops_per_node[i] == loops[i].size() &&
                        hintRows(sets[i]);
    std::size_t hint_off = 0, hint_row = 0;  // the hint's queries: row r, node i, loop v at r·hint_row + hint_off + v
    if (hint_i) {
      for (std::size_t k = 0; k < hint->loops_per_node.size(); ++k) {
        if (k < i) hint_off += hint->loops_per_node[k];
        hint_row += hint->loops_per_node[k];
      }
      if (hint->y.size() != hint_row * static_cast<std::size_t>(hint->H.rows())) hint_row = 0;  // malformed: no hint
    }
    std::vector<IVector> queries, hinted_c;
    std::vector<const std::vector<std::pair<int, double>>*> hinted_y;
    std::vector<std::size_t> offset;
    std::vector<bool> from_hint;
    for (std::size_t j : distinct) {
      const bool h = hint_i && hint_row > 0 && hintRows(sets[j]);
      from_hint.push_back(h);
      offset.push_back(h ? hinted_c.size() : queries.size());
      for (Index r = 0; r < sets[j].rows(); ++r) {
        const IVector f = toInterval(VectorXd(sets[j].H.row(r).transpose()));
        for (std::size_t v = 0; v < loops[i].size(); ++v) {
          if (h) {
            hinted_c.push_back(mul(loops[i][v].transpose(), f));
            hinted_y.push_back(&hint->y[static_cast<std::size_t>(r) * hint_row + hint_off + v]);
          } else {
            queries.push_back(mul(loops[i][v].transpose(), f));
          }
        }
      }
    }
    const std::vector<double> lp_values = supportUpperAll(sets[i], queries);
    std::vector<double> hinted_values(hinted_c.size());
    detail::parallelFor(static_cast<long>(hinted_c.size()), [&](long k) {
      const auto u = static_cast<std::size_t>(k);
      hinted_values[u] = VerifiedPolytope::dualBound(sets[i], *hinted_y[u], hinted_c[u], V.box());
    });
    const std::size_t nl = loops[i].size();
    for (std::size_t s = 0; s < successors[i].size(); ++s) {
      const auto j = static_cast<std::size_t>(successors[i][s]);
      const std::size_t base = offset[alias[s]];
      const std::vector<double>& values = from_hint[alias[s]] ? hinted_values : lp_values;
      for (Index r = 0; r < sets[j].rows(); ++r)
        for (std::size_t v = 0; v < nl; ++v) {
          const double value = values[base + static_cast<std::size_t>(r) * nl + v];
          account(res, value, sets[j].h[r], [&] {
            return "node index " + std::to_string(i) + " -> " + std::to_string(j) + ", row " + std::to_string(r) +
                   ", loop " + std::to_string(v);
          });
        }
    }
  }
  res.holds = res.checks > 0 && res.worst_slack >= slack;
  return res;
}

CheckResult containmentCheck(const core::HPolytope& S, const core::HPolytope& C, double slack) {
  CheckResult res;
  VerifiedPolytope V(S);
  if (!V.ok()) {
    res.where = V.why();
    res.worst_slack = -kInf;
    return res;
  }
  for (Index r = 0; r < C.rows(); ++r)
    account(res, V.supportUpper(VectorXd(C.H.row(r).transpose())), C.h[r], [&] { return "row " + std::to_string(r); });
  res.holds = res.checks > 0 && res.worst_slack >= slack;
  return res;
}

}  // namespace tubewalk::design::verified
