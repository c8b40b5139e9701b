// Primal-dual interior-point method with a block-sparse Schur complement (sdp_sparse.hpp,
// decision 125). Notation of CSDP: primal max tr(C X) s.t. tr(A_i X) = c_i, X ⪰ 0, with
// C = −F0; dual (ours) min cᵀy s.t. Z = F(y) = F0 + Σ y_i A_i ⪰ 0. HKM direction from
// (X + dX)(Z + dZ) = σμ I (symmetrised dX), Mehrotra predictor-corrector:
//   M dy = σμ A(Z⁻¹) − c − A(X R_d Z⁻¹) − A(dX_a dZ_a Z⁻¹),   M_ij = tr(A_i X A_j Z⁻¹),
//   dZ = Σ dy_i A_i + R_d,  dX = σμ Z⁻¹ − X − X dZ Z⁻¹ − dX_a dZ_a Z⁻¹,   R_d = F(y) − Z.
#include "tubewalk/design/sdp_sparse.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::design {

MatrixXd StructuredSdp::evaluateBlock(int b, const VectorXd& y) const {
  const Block& B = blocks.at(static_cast<std::size_t>(b));
  const Index r = B.basis.cols();
  MatrixXd S = MatrixXd::Zero(r, r);
  for (const Term& t : B.terms) {
    S(t.p, t.q) += t.alpha * y[t.var];
    S(t.q, t.p) += t.alpha * y[t.var];
  }
  MatrixXd F = B.constant;
  F.noalias() += B.basis * S * B.basis.transpose();
  return F;
}

SdpProblem StructuredSdp::toSdpProblem() const {
  SdpProblem p;
  for (int i = 0; i < variableCount(); ++i) p.addVariable(c[i]);
  for (const Block& B : blocks) {
    const int s = static_cast<int>(B.basis.rows());
    const int b = p.addBlock(s);
    for (int r = 0; r < s; ++r)
      for (int col = r; col < s; ++col) p.addConstant(b, r, col, B.constant(r, col));
    for (const Term& t : B.terms) {
      const VectorXd& cp = B.basis.col(t.p);
      const VectorXd& cq = B.basis.col(t.q);
      const MatrixXd A = t.alpha * (cp * cq.transpose() + cq * cp.transpose());
      for (int r = 0; r < s; ++r)
        for (int col = r; col < s; ++col)
          if (A(r, col) != 0.0) p.addCoefficient(t.var, b, r, col, A(r, col));
    }
  }
  return p;
}

namespace {

/// Sparse symmetric matrix of dense group×group blocks, its block Cholesky factor (in place) and
/// solves. Groups are eliminated in a minimum-degree order of the group graph; slot(i, k) holds
/// the block of the later-eliminated group i against group k.
class BlockCholesky {
 public:
  BlockCholesky(const std::vector<int>& group_start, const std::vector<std::set<int>>& adjacency) : start_(group_start) {
    const int ng = static_cast<int>(group_start.size()) - 1;
    // Minimum degree on the group graph (ties: smallest group), with the fill it creates.
    std::vector<std::set<int>> adj = adjacency;
    std::vector<bool> done(static_cast<std::size_t>(ng), false);
    order_.reserve(static_cast<std::size_t>(ng));
    std::vector<std::vector<int>> nb(static_cast<std::size_t>(ng));
    for (int step = 0; step < ng; ++step) {
      int best = -1;
      std::size_t deg = 0;
      for (int g = 0; g < ng; ++g)
        if (!done[static_cast<std::size_t>(g)] && (best < 0 || adj[static_cast<std::size_t>(g)].size() < deg)) {
          best = g;
          deg = adj[static_cast<std::size_t>(g)].size();
        }
      done[static_cast<std::size_t>(best)] = true;
      order_.push_back(best);
      const std::vector<int> ns(adj[static_cast<std::size_t>(best)].begin(), adj[static_cast<std::size_t>(best)].end());
      nb[static_cast<std::size_t>(best)] = ns;
      for (int a : ns) {
        adj[static_cast<std::size_t>(a)].erase(best);
        for (int b : ns)
          if (a != b) adj[static_cast<std::size_t>(a)].insert(b);
      }
    }
    pos_.assign(static_cast<std::size_t>(ng), 0);
    for (int k = 0; k < ng; ++k) pos_[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] = k;
    // Slots: the diagonal of every group and (i, k) for i in nb[k] (nb[k] eliminated after k).
    rows_.resize(static_cast<std::size_t>(ng));
    diag_.resize(static_cast<std::size_t>(ng));
    for (int g = 0; g < ng; ++g) diag_[static_cast<std::size_t>(g)] = newSlot(g, g);
    for (int k = 0; k < ng; ++k) {
      const int g = order_[static_cast<std::size_t>(k)];
      std::vector<int> r = nb[static_cast<std::size_t>(g)];
      std::sort(r.begin(), r.end(), [this](int a, int b) { return pos_[static_cast<std::size_t>(a)] < pos_[static_cast<std::size_t>(b)]; });
      for (int i : r) rows_[static_cast<std::size_t>(g)].push_back({i, newSlot(i, g)});
    }
  }

  /// Slot of the (row group i, column group k) pair, pos(i) ≥ pos(k); −1 when not stored.
  [[nodiscard]] int slot(int i, int k) const {
    if (i == k) return diag_[static_cast<std::size_t>(i)];
    const auto it = index_.find({i, k});
    return it == index_.end() ? -1 : it->second;
  }
  [[nodiscard]] int pos(int g) const { return pos_[static_cast<std::size_t>(g)]; }
  [[nodiscard]] MatrixXd& block(int s) { return slots_[static_cast<std::size_t>(s)]; }
  [[nodiscard]] std::size_t slotCount() const { return slots_.size(); }
  void setZero() {
    for (auto& m : slots_) m.setZero();
  }
  [[nodiscard]] const std::vector<MatrixXd>& slots() const { return slots_; }
  void assign(const std::vector<MatrixXd>& values) { slots_ = values; }

  /// Factors in place; false when a pivot block is not positive definite.
  bool factor() {
    for (int g : order_) {
      MatrixXd& D = slots_[static_cast<std::size_t>(diag_[static_cast<std::size_t>(g)])];
      Eigen::LLT<Eigen::Ref<MatrixXd>> llt(D);  // in place: D holds L_gg in its lower triangle
      if (llt.info() != Eigen::Success) return false;
      const auto& rs = rows_[static_cast<std::size_t>(g)];
      for (const auto& [i, s] : rs) {
        MatrixXd& Lig = slots_[static_cast<std::size_t>(s)];
        D.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(Lig);  // L_ig = M_ig L_gg⁻ᵀ
      }
      for (std::size_t a = 0; a < rs.size(); ++a) {
        const MatrixXd& La = slots_[static_cast<std::size_t>(rs[a].second)];
        for (std::size_t b = 0; b <= a; ++b) {
          const MatrixXd& Lb = slots_[static_cast<std::size_t>(rs[b].second)];
          const int t = slot(rs[a].first, rs[b].first);
          slots_[static_cast<std::size_t>(t)].noalias() -= La * Lb.transpose();
        }
      }
    }
    return true;
  }

  /// Solves (L Lᵀ) x = b in place (b in variable order).
  void solve(VectorXd& x) const {
    for (int g : order_) {
      auto xg = x.segment(start_[static_cast<std::size_t>(g)], size(g));
      slots_[static_cast<std::size_t>(diag_[static_cast<std::size_t>(g)])].triangularView<Eigen::Lower>().solveInPlace(xg);
      for (const auto& [i, s] : rows_[static_cast<std::size_t>(g)])
        x.segment(start_[static_cast<std::size_t>(i)], size(i)).noalias() -= slots_[static_cast<std::size_t>(s)] * xg;
    }
    for (auto it = order_.rbegin(); it != order_.rend(); ++it) {
      const int g = *it;
      auto xg = x.segment(start_[static_cast<std::size_t>(g)], size(g));
      for (const auto& [i, s] : rows_[static_cast<std::size_t>(g)])
        xg.noalias() -= slots_[static_cast<std::size_t>(s)].transpose() * x.segment(start_[static_cast<std::size_t>(i)], size(i));
      slots_[static_cast<std::size_t>(diag_[static_cast<std::size_t>(g)])].triangularView<Eigen::Lower>().transpose().solveInPlace(xg);
    }
  }

  /// y = M x for a matrix in this block structure given by its (unfactored) slots.
  void multiply(const std::vector<MatrixXd>& m, const VectorXd& x, VectorXd& y) const {
    y.setZero(x.size());
    const int ng = static_cast<int>(order_.size());
    for (int g = 0; g < ng; ++g) {
      y.segment(start_[static_cast<std::size_t>(g)], size(g)).noalias() +=
          m[static_cast<std::size_t>(diag_[static_cast<std::size_t>(g)])] * x.segment(start_[static_cast<std::size_t>(g)], size(g));
      for (const auto& [i, s] : rows_[static_cast<std::size_t>(g)]) {
        const MatrixXd& S = m[static_cast<std::size_t>(s)];
        y.segment(start_[static_cast<std::size_t>(i)], size(i)).noalias() += S * x.segment(start_[static_cast<std::size_t>(g)], size(g));
        y.segment(start_[static_cast<std::size_t>(g)], size(g)).noalias() += S.transpose() * x.segment(start_[static_cast<std::size_t>(i)], size(i));
      }
    }
  }

  [[nodiscard]] int size(int g) const {
    return start_[static_cast<std::size_t>(g) + 1] - start_[static_cast<std::size_t>(g)];
  }

 private:
  int newSlot(int i, int k) {
    slots_.push_back(MatrixXd::Zero(size(i), size(k)));
    const int s = static_cast<int>(slots_.size()) - 1;
    if (i != k) index_[{i, k}] = s;
    return s;
  }

  std::vector<int> start_;
  std::vector<int> order_, pos_;
  std::vector<int> diag_;
  std::vector<std::vector<std::pair<int, int>>> rows_;  // per group: (later group, slot)
  std::map<std::pair<int, int>, int> index_;
  std::vector<MatrixXd> slots_;
};

/// Per-block scatter data: terms in struct-of-arrays form and the Schur slots they hit.
struct BlockPlan {
  std::vector<int> var, p, q, group, local;  // per term (group: index into groups)
  std::vector<double> alpha;
  std::vector<int> groups;                   // distinct groups of the block
  std::vector<int> slot;                     // groups × groups: slot of (a, b) when pos(a) ≥ pos(b), else −1
  /// Runs of consecutive terms of one group with consecutive local indices (first term, length).
  std::vector<std::pair<int, int>> runs;
};

struct BlockState {
  MatrixXd X, Z, W, Rd, dX, dZ, XdZa;  // XdZa: dX_a dZ_a of the predictor
};

/// M ← (M + Mᵀ)/2 (through a temporary: the transpose aliases M).
void symmetrize(MatrixXd& M) {
  const MatrixXd t = M.transpose();
  M += t;
  M *= 0.5;
}

/// Largest α with M + α dM ⪰ 0, given the lower Cholesky factor L of M (M = L Lᵀ).
double maxStep(const MatrixXd& L, const MatrixXd& dM) {
  MatrixXd T = L.triangularView<Eigen::Lower>().solve(dM);
  T = L.triangularView<Eigen::Lower>().solve(T.transpose().eval());  // L⁻¹ dM L⁻ᵀ
  symmetrize(T);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(T, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (!std::isfinite(lmin)) return 0.0;
  return lmin >= 0.0 ? std::numeric_limits<double>::infinity() : -1.0 / lmin;
}

double frob2(const MatrixXd& M) { return M.squaredNorm(); }

}  // namespace

SdpSolution solveStructuredSdp(const StructuredSdp& prob, const SdpOptions& options) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  SdpSolution sol;
  const int nv = prob.variableCount();
  sol.y = VectorXd::Zero(nv);
  auto finish = [&](SdpSolution& s) {
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
  };
  const int ng = static_cast<int>(prob.group_start.size()) - 1;
  if (nv == 0 || prob.blocks.empty() || ng < 1 || prob.group_start.front() != 0 || prob.group_start.back() != nv) {
    sol.status = SdpStatus::kInvalid;
    sol.solver_status = "sparse-ipm: not run (no blocks, no variables or groups not covering the variables)";
    return finish(sol);
  }
  std::vector<int> var_group(static_cast<std::size_t>(nv)), var_local(static_cast<std::size_t>(nv));
  for (int g = 0; g < ng; ++g)
    for (int i = prob.group_start[static_cast<std::size_t>(g)]; i < prob.group_start[static_cast<std::size_t>(g) + 1]; ++i) {
      var_group[static_cast<std::size_t>(i)] = g;
      var_local[static_cast<std::size_t>(i)] = i - prob.group_start[static_cast<std::size_t>(g)];
    }

  // Group graph and Schur structure.
  const std::size_t nb = prob.blocks.size();
  std::vector<std::set<int>> adjacency(static_cast<std::size_t>(ng));
  std::vector<bool> used(static_cast<std::size_t>(nv), false);
  std::vector<BlockPlan> plan(nb);
  long long N = 0;  // Σ block sizes
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& B = prob.blocks[b];
    const Index s = B.basis.rows(), r = B.basis.cols();
    if (s < 1 || B.constant.rows() != s || B.constant.cols() != s) {
      sol.status = SdpStatus::kInvalid;
      sol.solver_status = "sparse-ipm: not run (block " + std::to_string(b) + ": constant and basis sizes differ)";
      return finish(sol);
    }
    N += s;
    BlockPlan& P = plan[b];
    std::set<int> gs;
    for (const auto& t : B.terms) {
      if (t.var < 0 || t.var >= nv || t.p < 0 || t.q < 0 || t.p >= r || t.q >= r) {
        sol.status = SdpStatus::kInvalid;
        sol.solver_status = "sparse-ipm: not run (block " + std::to_string(b) + ": term outside the variables or the basis)";
        return finish(sol);
      }
      gs.insert(var_group[static_cast<std::size_t>(t.var)]);
      used[static_cast<std::size_t>(t.var)] = true;
    }
    P.groups.assign(gs.begin(), gs.end());
    for (int a : P.groups)
      for (int c : P.groups)
        if (a != c) adjacency[static_cast<std::size_t>(a)].insert(c);
    for (const auto& t : B.terms) {
      P.var.push_back(t.var);
      P.p.push_back(t.p);
      P.q.push_back(t.q);
      P.alpha.push_back(t.alpha);
      P.group.push_back(static_cast<int>(std::lower_bound(P.groups.begin(), P.groups.end(), var_group[static_cast<std::size_t>(t.var)]) - P.groups.begin()));
      P.local.push_back(var_local[static_cast<std::size_t>(t.var)]);
    }
  }
  for (int i = 0; i < nv; ++i)
    if (!used[static_cast<std::size_t>(i)]) {
      sol.status = SdpStatus::kInvalid;
      sol.solver_status = "sparse-ipm: not run (variable " + std::to_string(i) + " appears in no block)";
      return finish(sol);
    }
  BlockCholesky chol(prob.group_start, adjacency);
  for (auto& P : plan) {
    const std::size_t k = P.groups.size();
    P.slot.assign(k * k, -1);
    for (std::size_t a = 0; a < k; ++a)
      for (std::size_t c = 0; c < k; ++c)
        if (chol.pos(P.groups[a]) >= chol.pos(P.groups[c])) P.slot[a * k + c] = chol.slot(P.groups[a], P.groups[c]);
    for (int t = 0; t < static_cast<int>(P.var.size());) {
      int e = t + 1;
      while (e < static_cast<int>(P.var.size()) && P.group[static_cast<std::size_t>(e)] == P.group[static_cast<std::size_t>(t)] &&
             P.local[static_cast<std::size_t>(e)] == P.local[static_cast<std::size_t>(t)] + (e - t))
        ++e;
      P.runs.emplace_back(t, e - t);
      t = e;
    }
  }

  // Initial point (SDPT3's rule per block): X = ξ I, Z = η I, y = 0.
  std::vector<BlockState> st(nb);
  double normC = 0.0, normF0 = 0.0;
  for (int i = 0; i < nv; ++i) normC += prob.c[i] * prob.c[i];
  normC = std::sqrt(normC);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& B = prob.blocks[b];
    const double s = static_cast<double>(B.basis.rows());
    std::map<int, double> anorm;
    for (const auto& t : B.terms) {
      const VectorXd& cp = B.basis.col(t.p);
      const VectorXd& cq = B.basis.col(t.q);
      const double pq = cp.dot(cq);
      anorm[t.var] += std::abs(t.alpha) * std::sqrt(2.0 * cp.squaredNorm() * cq.squaredNorm() + 2.0 * pq * pq);
    }
    double xi = std::max(10.0, std::sqrt(s)), eta = std::max(10.0, std::sqrt(s));
    for (const auto& [v, a] : anorm) {
      xi = std::max(xi, s * (1.0 + std::abs(prob.c[v])) / (1.0 + a));
      eta = std::max(eta, a);
    }
    eta = std::max(eta, B.constant.norm());
    normF0 += B.constant.squaredNorm();
    st[b].X = xi * MatrixXd::Identity(B.basis.rows(), B.basis.rows());
    st[b].Z = eta * MatrixXd::Identity(B.basis.rows(), B.basis.rows());
  }
  normF0 = std::sqrt(normF0);

  VectorXd y = VectorXd::Zero(nv);
  std::vector<MatrixXd> LX(nb), LZ(nb);
  VectorXd rhs(nv), dy(nv), dya(nv);
  std::vector<MatrixXd> mraw;
  MatrixXd local;  // Schur contribution of one block (terms × terms)
  auto applyA = [&](std::size_t b, const MatrixXd& Nmat, VectorXd& out, double scale) {
    const auto& B = prob.blocks[b];
    const MatrixXd Nc = B.basis.transpose() * Nmat * B.basis;
    const BlockPlan& P = plan[b];
    for (std::size_t t = 0; t < P.var.size(); ++t)
      out[P.var[t]] += scale * P.alpha[t] * (Nc(P.p[t], P.q[t]) + Nc(P.q[t], P.p[t]));
  };
  auto combine = [&](std::size_t b, const VectorXd& d) {  // Σ_i d_i A_{i,b}
    const auto& B = prob.blocks[b];
    const BlockPlan& P = plan[b];
    const Index r = B.basis.cols();
    MatrixXd S = MatrixXd::Zero(r, r);
    for (std::size_t t = 0; t < P.var.size(); ++t) {
      const double v = P.alpha[t] * d[P.var[t]];
      S(P.p[t], P.q[t]) += v;
      S(P.q[t], P.p[t]) += v;
    }
    return MatrixXd(B.basis * S * B.basis.transpose());
  };

  // Schur solves with two steps of iterative refinement against the assembled M (the factor
  // loses accuracy as M grows ill-conditioned near the optimum; the primal residual would drift).
  VectorXd resid(nv), corr(nv);
  auto schurSolve = [&](const VectorXd& b, VectorXd& x) {
    x = b;
    chol.solve(x);
    for (int r = 0; r < 2; ++r) {
      chol.multiply(mraw, x, resid);
      resid = b - resid;
      if (!(resid.norm() > 1e-15 * b.norm())) break;
      corr = resid;
      chol.solve(corr);
      x += corr;
    }
  };
  std::string reason = "maximum iterations";
  SdpStatus status = SdpStatus::kFailed;
  double pobj = 0.0, dobj = 0.0, relgap = 1.0, pinf = 1.0, dinf = 1.0;
  // Best dual-feasible iterate (R_d ≈ 0, Z ≻ 0: F(y) ⪰ 0): returned when the run ends without
  // convergence (a lost factorisation or the iteration limit after dual feasibility).
  VectorXd best_y;
  double best_dobj = std::numeric_limits<double>::infinity();
  int best_it = -1;
  int stalled = 0;
  auto last_report = t0;
  int it = 0;
  double alpha_p = 0.0, alpha_d = 0.0;
  for (;; ++it) {
    // Residuals and measures.
    VectorXd AX = VectorXd::Zero(nv);
    double gapsum = 0.0, dres = 0.0, pval = 0.0;
    for (std::size_t b = 0; b < nb; ++b) {
      BlockState& S = st[b];
      S.Rd = combine(b, y);
      S.Rd += prob.blocks[b].constant;
      S.Rd -= S.Z;
      dres += frob2(S.Rd);
      gapsum += (S.X.cwiseProduct(S.Z)).sum();
      pval -= (prob.blocks[b].constant.cwiseProduct(S.X)).sum();
      applyA(b, S.X, AX, 1.0);
    }
    const double mu = gapsum / static_cast<double>(N);
    pobj = pval;
    dobj = prob.c.dot(y);
    relgap = std::abs(dobj - pobj) / (1.0 + std::abs(dobj) + std::abs(pobj));
    pinf = (prob.c - AX).norm() / (1.0 + normC);
    dinf = std::sqrt(dres) / (1.0 + normF0);
    if (dinf <= 1e-12 && std::isfinite(dobj) && dobj < best_dobj) {
      best_dobj = dobj;
      best_y = y;
      best_it = it;
    }
    if (!std::isfinite(relgap) || !std::isfinite(pinf) || !std::isfinite(dinf)) {
      reason = "NaN or Inf";
      status = SdpStatus::kFailed;
      break;
    }
    if (pinf <= options.tolerance && dinf <= options.tolerance && relgap <= options.tolerance) {
      reason = "solved";
      status = SdpStatus::kOptimal;
      break;
    }
    // Dual feasible with a closed gap while the primal step has stalled (its residual is lost
    // to cancellation near the boundary): the dual point is as good as it gets.
    stalled = (dinf <= options.tolerance && relgap <= options.tolerance && it > 0 && alpha_p < 1e-3) ? stalled + 1 : 0;
    if (stalled >= 3) {
      reason = "dual converged, primal step stalled";
      status = SdpStatus::kInaccurate;
      break;
    }
    if (it >= options.max_iterations) {
      status = (pinf <= 1e-6 && dinf <= 1e-6 && relgap <= 1e-6) ? SdpStatus::kInaccurate : SdpStatus::kFailed;
      reason = status == SdpStatus::kInaccurate ? "maximum iterations (reduced accuracy)" : "maximum iterations";
      break;
    }
    if (it > 0 && alpha_p < 1e-8 && alpha_d < 1e-8) {
      status = (pinf <= 1e-6 && dinf <= 1e-6 && relgap <= 1e-6) ? SdpStatus::kInaccurate : SdpStatus::kFailed;
      reason = "lack of progress";
      break;
    }
    if (core::budgetExpired()) {
      reason = "stopped: time limit";
      status = SdpStatus::kFailed;
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (core::activeBudget() != nullptr && (it == 0 || now - last_report >= std::chrono::milliseconds(500))) {
      last_report = now;
      char buf[160];
      std::snprintf(buf, sizeof buf, "SDP iteration %d, primal %.6g, dual %.6g", it + 1, pobj, dobj);
      core::reportProgress(options.label.empty() ? std::string(buf) : options.label + ": " + buf);
    }

    // Factors of X and Z, Z⁻¹, and the Schur complement.
    bool ok = true;
    chol.setZero();
    for (std::size_t b = 0; b < nb && ok; ++b) {
      BlockState& S = st[b];
      Eigen::LLT<MatrixXd> lx(S.X), lz(S.Z);
      if (lx.info() != Eigen::Success || lz.info() != Eigen::Success) {
        ok = false;
        break;
      }
      LX[b] = lx.matrixL();
      LZ[b] = lz.matrixL();
      S.W = lz.solve(MatrixXd::Identity(S.Z.rows(), S.Z.rows()));
      symmetrize(S.W);
      const auto& B = prob.blocks[b];
      const MatrixXd Xc = B.basis.transpose() * S.X * B.basis;
      const MatrixXd Wc = B.basis.transpose() * S.W * B.basis;
      const BlockPlan& P = plan[b];
      const std::size_t T = P.var.size(), k = P.groups.size();
      local.resize(static_cast<Index>(T), static_cast<Index>(T));
      for (std::size_t t1 = 0; t1 < T; ++t1) {
        const int p1 = P.p[t1], q1 = P.q[t1];
        const double a1 = P.alpha[t1];
        for (std::size_t t2 = 0; t2 <= t1; ++t2) {
          const int p2 = P.p[t2], q2 = P.q[t2];
          const double v = a1 * P.alpha[t2] *
                           (Xc(q1, p2) * Wc(q2, p1) + Xc(q1, q2) * Wc(p2, p1) + Xc(p1, p2) * Wc(q2, q1) + Xc(p1, q2) * Wc(p2, q1));
          local(static_cast<Index>(t1), static_cast<Index>(t2)) = v;
          local(static_cast<Index>(t2), static_cast<Index>(t1)) = v;
        }
      }
      // Scatter: entry (i, j) goes to the slot of (group i, group j) when pos(i) ≥ pos(j); the
      // mirrored entry (j, i) of the full local matrix covers the other case.
      for (const auto& [ta, la] : P.runs)
        for (const auto& [tb, lb] : P.runs) {
          const int sl = P.slot[static_cast<std::size_t>(P.group[static_cast<std::size_t>(ta)]) * k +
                                static_cast<std::size_t>(P.group[static_cast<std::size_t>(tb)])];
          if (sl < 0) continue;
          chol.block(sl).block(P.local[static_cast<std::size_t>(ta)], P.local[static_cast<std::size_t>(tb)], la, lb) +=
              local.block(ta, tb, la, lb);
        }
    }
    if (!ok) {
      reason = "X or Z lost definiteness";
      status = SdpStatus::kFailed;
      break;
    }
    mraw = chol.slots();
    bool factored = chol.factor();
    double maxdiag = 0.0;
    for (int g = 0; g < ng && !factored; ++g) maxdiag = std::max(maxdiag, mraw[static_cast<std::size_t>(chol.slot(g, g))].diagonal().cwiseAbs().maxCoeff());
    for (double reg = 1e-13; !factored && reg < 1e-5; reg *= 100.0) {
      chol.assign(mraw);
      for (int g = 0; g < ng; ++g) chol.block(chol.slot(g, g)).diagonal().array() += reg * maxdiag;
      factored = chol.factor();
    }
    if (!factored) {
      reason = "Schur complement singular";
      status = SdpStatus::kFailed;
      break;
    }

    // Predictor.
    rhs = -prob.c;
    for (std::size_t b = 0; b < nb; ++b) {
      const BlockState& S = st[b];
      if (S.Rd.squaredNorm() > 0.0) applyA(b, MatrixXd(-S.X * S.Rd * S.W), rhs, 1.0);
    }
    schurSolve(rhs, dya);
    double ap = std::numeric_limits<double>::infinity(), ad = ap;
    double tXZ = 0.0, tdXZ = 0.0, tXdZ = 0.0, tdXdZ = 0.0;
    for (std::size_t b = 0; b < nb; ++b) {
      BlockState& S = st[b];
      S.dZ = combine(b, dya) + S.Rd;
      S.dX = -S.X - S.X * S.dZ * S.W;
      symmetrize(S.dX);
      ap = std::min(ap, maxStep(LX[b], S.dX));
      ad = std::min(ad, maxStep(LZ[b], S.dZ));
      tXZ += S.X.cwiseProduct(S.Z).sum();
      tdXZ += S.dX.cwiseProduct(S.Z).sum();
      tXdZ += S.X.cwiseProduct(S.dZ).sum();
      tdXdZ += S.dX.cwiseProduct(S.dZ).sum();
      S.XdZa = S.dX * S.dZ;
    }
    const double apa = std::min(1.0, ap), ada = std::min(1.0, ad);
    const double mu_aff = (tXZ + apa * tdXZ + ada * tXdZ + apa * ada * tdXdZ) / static_cast<double>(N);
    const double expon = std::max(1.0, 3.0 * std::min(apa, ada) * std::min(apa, ada));
    const double sigma = std::min(1.0, std::pow(std::max(0.0, mu_aff) / mu, expon));

    // Corrector.
    rhs = -prob.c;
    for (std::size_t b = 0; b < nb; ++b) {
      const BlockState& S = st[b];
      MatrixXd Nm = sigma * mu * S.W - S.XdZa * S.W;
      if (S.Rd.squaredNorm() > 0.0) Nm.noalias() -= S.X * S.Rd * S.W;
      applyA(b, Nm, rhs, 1.0);
    }
    schurSolve(rhs, dy);
    ap = std::numeric_limits<double>::infinity();
    ad = ap;
    for (std::size_t b = 0; b < nb; ++b) {
      BlockState& S = st[b];
      S.dZ = combine(b, dy) + S.Rd;
      S.dX = sigma * mu * S.W - S.X - S.X * S.dZ * S.W - S.XdZa * S.W;
      symmetrize(S.dX);
      ap = std::min(ap, maxStep(LX[b], S.dX));
      ad = std::min(ad, maxStep(LZ[b], S.dZ));
    }
    const double tau = std::min(0.995, 0.9 + 0.09 * std::min(apa, ada));
    alpha_p = std::min(1.0, tau * ap);
    alpha_d = std::min(1.0, tau * ad);
    for (std::size_t b = 0; b < nb; ++b) {
      BlockState& S = st[b];
      S.X += alpha_p * S.dX;
      S.Z += alpha_d * S.dZ;
    }
    y += alpha_d * dy;
  }
  sol.iterations = it;
  sol.y = y;
  if (status != SdpStatus::kOptimal && best_it >= 0 && best_it != it) {
    sol.y = best_y;
    dobj = best_dobj;
    reason += "; the best dual-feasible iterate (" + std::to_string(best_it) + ") returned";
  }
  sol.primal_objective = pobj;
  sol.dual_objective = dobj;
  sol.status = status;
  char buf[400];
  std::snprintf(buf, sizeof buf, "sparse-ipm: %s (%d iterations, gap %.2g, primal infeasibility %.2g, dual infeasibility %.2g)",
                reason.c_str(), it, relgap, pinf, dinf);
  sol.solver_status = buf;
  return finish(sol);
}

}  // namespace tubewalk::design
